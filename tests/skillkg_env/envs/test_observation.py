"""The KG-subgraph observation: node order, features, candidates, positions, padding."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from kg.schema import RELATIONS
from skillkg_env.observation import (
    CANDIDATE_START,
    HOP,
    IS_CANDIDATE,
    IS_TASK,
    X,
    Y,
    feature_names,
)

ALL = "SkillKG/AllTasks-v0"


def _reset(task: str = "Pour_Coffee_e", **kwargs):
    env = gym.make(ALL, **kwargs)
    return env, *env.reset(seed=0, options={"task": task})


def test_dict_shapes_with_the_packaged_catalogue() -> None:
    _, obs, _ = _reset()
    shapes = {key: value.shape for key, value in obs.items()}
    assert shapes == {
        "node_features": (128, 24),
        "node_mask": (128,),
        "node_id": (128,),
        "edge_index": (2, 512),
        "edge_type": (512,),
        "edge_mask": (512,),
        "task_index": (1,),
        "task_type": (3,),
        "candidate_index": (9,),
        "candidate_mask": (9,),
        "object_index": (4,),
        "object_positions": (4, 2),
        "object_mask": (4,),
        "area_positions": (4, 2),
    }
    assert len(feature_names(9)) == 24


def test_nodes_follow_the_subgraph_order_then_the_candidates() -> None:
    env, obs, info = _reset()
    kb = env.unwrapped.kb
    sub = kb.k_hop("Pour_Coffee_e.t", 2)
    names = info["node_names"]
    assert names[: len(sub.nodes)] == sub.nodes
    extra = names[len(sub.nodes) :]
    assert set(extra) <= {f"{c}.t" for c in env.unwrapped.candidate_names}
    n = len(names)
    assert obs["node_mask"].sum() == n and obs["node_mask"][:n].all()
    assert obs["task_index"][0] == 0 and obs["node_features"][0, IS_TASK] == 1
    assert obs["node_features"][:, IS_TASK].sum() == 1
    assert obs["node_features"][n - 1, HOP] == 1.0  # an added candidate: k + 1 hops
    vocabulary = [e.name for e in kb.entities()]
    assert [vocabulary[i] for i in obs["node_id"][:n]] == list(names)


def test_candidates_are_marked_in_action_order() -> None:
    env, obs, info = _reset()
    assert obs["candidate_mask"].all()
    for slot, index in enumerate(obs["candidate_index"]):
        assert info["node_names"][index] == f"{env.unwrapped.candidate_names[slot]}.t"
        row = obs["node_features"][index]
        assert row[IS_CANDIDATE] == 1 and row[CANDIDATE_START + slot] == 1
    assert obs["node_features"][:, IS_CANDIDATE].sum() == 9


def test_edges_are_the_stored_triples() -> None:
    env, obs, info = _reset()
    kb, names = env.unwrapped.kb, info["node_names"]
    stored = set(kb.triples())
    e = int(obs["edge_mask"].sum())
    assert e > 0 and obs["edge_mask"][:e].all() and not obs["edge_mask"][e:].any()
    for head, tail, relation in zip(*obs["edge_index"][:, :e], obs["edge_type"][:e], strict=True):
        triple = (names[head], RELATIONS[relation], names[tail])
        assert any((t.head, t.relation, t.tail) == triple for t in stored)


def test_object_labels_and_positions_are_given() -> None:
    _, obs, info = _reset()
    assert info["objects"] == {
        "cup.o": [0.5, 0.0],
        "kettle.o": [0.35, -0.3],
        "spoon.o": [0.65, 0.22],
        "coffee_e.o": [0.35, 0.3],
    }
    assert obs["object_mask"].all()
    np.testing.assert_allclose(obs["object_positions"][3], [0.35, 0.3])
    beverage = obs["object_index"][3]
    assert info["node_names"][beverage] == "coffee_e.o"
    np.testing.assert_allclose(obs["node_features"][beverage, [X, Y]], [0.35, 0.3])
    np.testing.assert_allclose(
        obs["area_positions"], [[0.5, 0.0], [0.35, 0.3], [0.35, -0.3], [0.65, 0.22]]
    )
    assert obs["task_type"].tolist() == [1, 0, 0]


def test_graph_mode_holds_the_same_graph() -> None:
    _, as_dict, _ = _reset()
    env, graph, info = _reset(obs_mode="graph")
    n, e = len(info["node_names"]), int(as_dict["edge_mask"].sum())
    assert graph in env.observation_space
    np.testing.assert_array_equal(graph.nodes, as_dict["node_features"][:n])
    np.testing.assert_array_equal(graph.edges, as_dict["edge_type"][:e])
    np.testing.assert_array_equal(graph.edge_links, as_dict["edge_index"][:, :e].T)


def test_small_paddings_truncate_but_keep_task_and_candidates() -> None:
    env, obs, info = _reset("Make_Coffee_d", max_nodes=12, max_edges=4)
    assert info["dropped_nodes"] > 0 and info["dropped_edges"] > 0
    assert len(info["node_names"]) == 12 and obs["candidate_mask"].all()
    assert info["node_names"][0] == "Make_Coffee_d.t"
    assert obs["edge_mask"].sum() == 4
    assert obs in env.observation_space


def test_k_hops_sets_the_depth() -> None:
    _, _, zero = _reset(k_hops=0)
    assert len(zero["node_names"]) == 1 + 9
    _, _, one = _reset(k_hops=1)
    _, _, three = _reset(k_hops=3)
    assert len(zero["node_names"]) < len(one["node_names"]) < len(three["node_names"])
    assert three["dropped_nodes"] == 0

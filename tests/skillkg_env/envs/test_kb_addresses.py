"""The environments on a store given by address: the embedded store, a file, shared by processes."""

from __future__ import annotations

import multiprocessing
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import skillkg_env  # noqa: F401
from kg.store import open as open_store
from skillkg_env.options import MAX_NODES, OptionError
from tests.skillkg_env.envs.test_neo4j_kb import _log_episodes

ALL = "SkillKG/AllTasks-v0"


def test_a_file_address_gives_the_embedded_stores_episodes(tmp_path: Path) -> None:
    address = f"sqlite:///{tmp_path / 'kb.sqlite'}"
    on_memory = gym.make(ALL, log_instances=True)
    on_file = gym.make(ALL, log_instances=True, kb=address)
    again = gym.make(ALL, kb=tmp_path / "kb.sqlite")  # a path works too; the file is full now
    try:
        for seed in range(4):
            obs_m, _ = on_memory.reset(seed=seed)
            obs_f, _ = on_file.reset(seed=seed)
            for key in obs_m:
                np.testing.assert_array_equal(obs_m[key], obs_f[key], err_msg=key)
            _, reward_m, _, _, info_m = on_memory.step(seed)
            obs_f, reward_f, _, _, info_f = on_file.step(seed)
            assert reward_m == reward_f and info_m.keys() == info_f.keys()
            assert info_m["sequence_correct"] == info_f["sequence_correct"]
            assert obs_f["node_mask"].sum() == obs_m["node_mask"].sum()
        np.testing.assert_array_equal(
            again.reset(seed=0)[0]["node_id"], on_memory.reset(seed=0)[0]["node_id"]
        )
    finally:
        for env in (on_memory, on_file, again):
            env.close()
    with open_store(address) as kb:
        assert (
            kb.stats().by_ktype["instance"] == on_memory.unwrapped.kb.stats().by_ktype["instance"]
        )


def test_processes_share_one_new_file(tmp_path: Path) -> None:
    address = f"sqlite:///{tmp_path / 'shared.sqlite'}"
    processes, episodes = 4, 10
    with multiprocessing.get_context("spawn").Pool(processes) as pool:
        logged = pool.starmap(_log_episodes, [(address, s, episodes) for s in range(processes)])
    names = [name for batch in logged for name in batch]
    assert len(names) == processes * episodes == len(set(names))
    priors = gym.make(ALL).unwrapped.candidates
    with open_store(address) as kb:
        assert {r.name for p in priors for r in kb.instances(p.name)} == set(names)


def test_logging_leaves_the_observation_alone_unless_asked() -> None:
    env = gym.make(ALL, split="train", log_instances=True)
    obs, _ = env.reset(seed=0, options={"task": "Pour_Soda_a"})
    obs_after, _, _, _, info = env.step(0)
    for key in obs:
        np.testing.assert_array_equal(obs[key], obs_after[key], err_msg=key)
    assert info["instance"] not in env.reset(options={"task": "Pour_Soda_a"})[1]["node_names"]
    watching = gym.make(ALL, split="train", log_instances=True, observe_instances=True)
    obs, _ = watching.reset(seed=0, options={"task": "Pour_Soda_a"})
    obs_after, _, _, _, info = watching.step(0)
    assert int(obs_after["node_mask"].sum()) == int(obs["node_mask"].sum()) + 4
    assert info["instance"] in watching.reset(options={"task": "Pour_Soda_a"})[1]["node_names"]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"max_nodes": 10**9}, f"max_nodes=1000000000 is above the limit {MAX_NODES}"),
        ({"max_edges": 10**9}, "max_edges=1000000000 is above the limit"),
        ({"k_hops": 10**6}, "k_hops=1000000 is above the limit"),
        ({"kb": "sqlite://host/kb.sqlite"}, "names no host"),
        ({"kb": "kb.txt"}, "not a knowledge-base address"),
        ({"kb": 3}, "must be a kg.store.KnowledgeBase, a knowledge-base address"),
        ({"observe_instances": "yes"}, "observe_instances='yes' must be a bool"),
    ],
)
def test_bad_sizes_and_addresses_are_named(kwargs: dict, message: str) -> None:
    with pytest.raises(OptionError, match=message.replace("(", r"\(")):
        gym.make(ALL, **kwargs)

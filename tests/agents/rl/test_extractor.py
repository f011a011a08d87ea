from __future__ import annotations

import numpy as np
import pytest
import torch
from stable_baselines3.common.preprocessing import preprocess_obs

from agents.rl.extractor import GraphExtractor, unpad
from tests.agents.rl.conftest import stack


@pytest.mark.parametrize("conv", ["gine", "rgcn"])
def test_output_shape_on_real_observations(template_env, observation_batch, conv):
    torch.manual_seed(0)
    extractor = GraphExtractor(template_env.observation_space, hidden=16, conv=conv, node_id_dim=8)
    features = extractor(observation_batch)
    layout = extractor.layout
    assert layout.n_candidates == 9
    assert features.shape == (36, layout.features_dim) == (36, extractor.features_dim)
    assert layout.features_dim == 16 * 10 + 9 + layout.extra_dim
    task, cands, mask, extras = layout.split(features)
    assert task.shape == (36, 16) and cands.shape == (36, 9, 16) and extras.shape[1] > 0
    assert mask.all()  # every prior is observed for every task
    assert torch.isfinite(features).all()


def test_unpad_drops_padding_and_finds_task_and_candidates(observation_batch, raw_observations):
    batch, task, candidates = unpad(observation_batch)
    node_counts = [int(o["node_mask"].sum()) for o in raw_observations]
    edge_counts = [int(o["edge_mask"].sum()) for o in raw_observations]
    assert batch.num_graphs == 36
    assert batch.x.shape[0] == sum(node_counts)
    assert batch.edge_index.shape[1] == sum(edge_counts)
    assert batch.ptr.tolist() == np.concatenate([[0], np.cumsum(node_counts)]).tolist()
    assert task.tolist() == batch.ptr[:-1].tolist()  # the task node is each graph's first
    first = raw_observations[0]
    assert candidates[0].tolist() == first["candidate_index"].tolist()
    assert torch.equal(
        batch.x[: node_counts[0]], torch.as_tensor(first["node_features"][: node_counts[0]])
    )


@pytest.mark.parametrize("conv", ["gine", "rgcn"])
def test_padding_is_ignored(template_env, raw_observations, conv):
    torch.manual_seed(0)
    extractor = GraphExtractor(template_env.observation_space, hidden=16, conv=conv, node_id_dim=8)
    space = template_env.observation_space
    clean = preprocess_obs(stack(raw_observations), space)
    rng = np.random.default_rng(0)
    noisy = []
    for obs in raw_observations:
        obs = {k: v.copy() for k, v in obs.items()}
        pad_nodes, pad_edges = obs["node_mask"] == 0, obs["edge_mask"] == 0
        obs["node_features"][pad_nodes] = rng.uniform(0, 1, obs["node_features"][pad_nodes].shape)
        obs["node_id"][pad_nodes] = rng.integers(0, 50, pad_nodes.sum())
        obs["edge_index"][:, pad_edges] = rng.integers(0, 128, (2, pad_edges.sum()))
        obs["edge_type"][pad_edges] = rng.integers(0, 24, pad_edges.sum())
        noisy.append(obs)
    with torch.no_grad():
        a = extractor(clean)
        b = extractor(preprocess_obs(stack(noisy), space))
    assert torch.equal(a, b)


def test_features_do_not_depend_on_the_rest_of_the_batch(template_env, raw_observations):
    torch.manual_seed(0)
    extractor = GraphExtractor(template_env.observation_space, hidden=16)
    space = template_env.observation_space
    with torch.no_grad():
        together = extractor(preprocess_obs(stack(raw_observations), space))
        alone = extractor(preprocess_obs(stack(raw_observations[5:6]), space))
    torch.testing.assert_close(together[5:6], alone)


def test_masked_candidate_reads_zeros(template_env, raw_observations):
    torch.manual_seed(0)
    extractor = GraphExtractor(template_env.observation_space, hidden=8)
    obs = {k: v.copy() for k, v in raw_observations[0].items()}
    obs["candidate_mask"][3] = 0
    with torch.no_grad():
        features = extractor(preprocess_obs(stack([obs]), template_env.observation_space))
    _, cands, mask, _ = extractor.layout.split(features)
    assert not mask[0, 3] and mask[0, [0, 1, 2, 4]].all()
    assert torch.equal(cands[0, 3], torch.zeros(8))


def test_bad_arguments_are_named(template_env):
    with pytest.raises(ValueError, match="conv="):
        GraphExtractor(template_env.observation_space, conv="gat")
    import gymnasium as gym

    space = gym.spaces.Dict({"node_features": template_env.observation_space["node_features"]})
    with pytest.raises(ValueError, match="obs_mode='dict'"):
        GraphExtractor(space)

"""The environments on a Neo4j knowledge base give the embedded store's answers."""

from __future__ import annotations

import multiprocessing
import uuid

import gymnasium as gym
import numpy as np
import pytest

import skillkg_env  # noqa: F401
from kg.neo4j_server import ConnectionSettings
from kg.store.neo4j import Neo4jStore
from skillkg_env.options import OptionError

pytestmark = pytest.mark.neo4j


def _episodes(env: gym.Env, seeds: list[int]) -> list[tuple[dict, float, dict]]:
    out = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        _, reward, _, _, info = env.step(seed % env.action_space.n)
        info = {k: v for k, v in info.items() if k != "instance"}
        out.append((obs, reward, info))
    return out


def test_bolt_address_gives_the_same_episodes(
    neo4j_settings: ConnectionSettings, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("SKILLKG_NEO4J_USER", neo4j_settings.user)
    monkeypatch.setenv("SKILLKG_NEO4J_PASSWORD", neo4j_settings.password)
    namespace = f"test-env-{uuid.uuid4().hex[:8]}"
    address = f"{neo4j_settings.uri}?namespace={namespace}"
    seeds = [0, 1, 2, 3]
    memory_env = gym.make("SkillKG/AllTasks-v0", log_instances=True)
    neo4j_env = gym.make("SkillKG/AllTasks-v0", log_instances=True, kb=address)
    try:
        on_memory = _episodes(memory_env, seeds)
        on_neo4j = _episodes(neo4j_env, seeds)
        for (obs_m, reward_m, info_m), (obs_n, reward_n, info_n) in zip(
            on_memory, on_neo4j, strict=True
        ):
            assert obs_m.keys() == obs_n.keys()
            for key in obs_m:
                np.testing.assert_array_equal(obs_m[key], obs_n[key], err_msg=key)
            assert reward_m == reward_n and info_m == info_n
        kb_m, kb_n = memory_env.unwrapped.kb, neo4j_env.unwrapped.kb
        logged = 0
        for prior in (f"{name}.t" for name in memory_env.unwrapped.candidate_names):
            records_m, records_n = kb_m.instances(prior), kb_n.instances(prior)
            logged += len(records_n)
            assert [(r.parameters, r.outcome) for r in records_m] == [
                (r.parameters, r.outcome) for r in records_n
            ]
            for r_m, r_n in zip(records_m, records_n, strict=True):
                steps_m = [s.signature for s in kb_m.action_sequence(r_m.name)]
                assert steps_m == [s.signature for s in kb_n.action_sequence(r_n.name)]
        assert logged == len(seeds)
    finally:
        memory_env.close()
        neo4j_env.close()
        with Neo4jStore(uri=neo4j_settings.uri, namespace=namespace) as store:
            store.clear()


def test_bad_address_is_named() -> None:
    with pytest.raises(OptionError, match=r"scheme 'http'.*accepted: memory:.*bolt"):
        gym.make("SkillKG/AllTasks-v0", kb="http://127.0.0.1:7474")


def _log_episodes(address: str, seed: int, episodes: int) -> list[str]:
    """One of several processes: open the environment on ``address``, log ``episodes``."""
    env = gym.make("SkillKG/AllTasks-v0", kb=address, log_instances=True)
    try:
        env.reset(seed=seed)
        names = []
        for episode in range(episodes):
            env.reset()
            _, _, _, _, info = env.step((seed + episode) % env.action_space.n)
            names.append(info["instance"])
        return names
    finally:
        env.close()


def test_environments_share_a_new_namespace(neo4j_settings: ConnectionSettings) -> None:
    namespace = f"test-env-{uuid.uuid4().hex[:8]}"
    address = f"{neo4j_settings.uri}?namespace={namespace}"
    processes, episodes = 4, 10
    try:
        with multiprocessing.get_context("spawn").Pool(processes) as pool:
            logged = pool.starmap(_log_episodes, [(address, s, episodes) for s in range(processes)])
        names = [name for batch in logged for name in batch]
        assert len(names) == processes * episodes == len(set(names))
        with Neo4jStore(uri=neo4j_settings.uri, namespace=namespace) as store:
            found = {
                r.name
                for p in gym.make("SkillKG/AllTasks-v0").unwrapped.candidates
                for r in store.instances(p.name)
            }
            assert found == set(names)
            memory = gym.make("SkillKG/AllTasks-v0").unwrapped.kb
            instance_entities = store.stats().by_ktype["instance"]
            assert store.stats().entities == memory.stats().entities + instance_entities
    finally:
        with Neo4jStore(uri=neo4j_settings.uri, namespace=namespace) as store:
            store.clear()

"""Writers that coexist: processes filling and logging into one store at the same time.

Four processes (spawned, so each has its own connection, as vector environments do) open one
new store at once: each tries the first fill (exactly one may write it, the others must find
it done), then logs instances of one template as fast as it can. Afterwards every instance a
process logged must be in the store exactly once, with nothing else added.
"""

from __future__ import annotations

import multiprocessing
import uuid
from pathlib import Path

import pytest

from kg.neo4j_server import ConnectionSettings
from kg.schema import KnowledgeType
from kg.store import open as open_store
from kg.store.neo4j import Neo4jStore
from tests.kg.store.test_contract import ENTITIES, TRIPLES

PROCESSES = 4
INSTANCES = 30  # per process
TEMPLATE = "Make_Coffee_a.t"  # three actions: an instance is 4 entities and 23 triples


def _fill_and_log(address: str, worker: int, count: int) -> tuple[bool, list[str]]:
    """One writer process: the first fill, then ``count`` logged instances."""
    with open_store(address) as kb:
        filled = kb.fill_if_empty(ENTITIES, TRIPLES)
        names = [
            kb.add_instance(TEMPLATE, {"worker": worker, "episode": i}, {"success": True}).name
            for i in range(count)
        ]
    return filled, names


def _run_writers(address: str) -> tuple[list[bool], list[str]]:
    context = multiprocessing.get_context("spawn")
    with context.Pool(PROCESSES) as pool:
        answers = pool.starmap(_fill_and_log, [(address, w, INSTANCES) for w in range(PROCESSES)])
    return [filled for filled, _ in answers], [n for _, names in answers for n in names]


def _check(address: str, filled: list[bool], logged: list[str]) -> None:
    assert sum(filled) == 1, f"exactly one process fills a new store, got {filled}"
    assert len(logged) == PROCESSES * INSTANCES == len(set(logged))
    with open_store(address) as kb:
        records = kb.instances(TEMPLATE)
        assert sorted(r.name for r in records) == sorted(logged)
        seen = sorted((r.parameters["worker"], r.parameters["episode"]) for r in records)
        assert seen == [(w, i) for w in range(PROCESSES) for i in range(INSTANCES)]
        assert all(len(r.actions) == 3 for r in records)
        stats = kb.stats()
        assert stats.entities == len(ENTITIES) + 4 * len(logged)
        assert stats.triples == len(TRIPLES) + 23 * len(logged)
        assert stats.by_ktype["instance"] == 4 * len(logged)
        assert len(kb.entities(ktype=KnowledgeType.INSTANCE)) == 4 * len(logged)


def test_processes_fill_and_log_one_file(tmp_path: Path) -> None:
    address = f"sqlite:///{tmp_path / 'shared.sqlite'}"
    filled, logged = _run_writers(address)
    _check(address, filled, logged)


@pytest.mark.neo4j
def test_processes_fill_and_log_one_neo4j_namespace(neo4j_settings: ConnectionSettings) -> None:
    namespace = f"test-writers-{uuid.uuid4().hex[:8]}"
    address = f"{neo4j_settings.uri}?namespace={namespace}"
    try:
        filled, logged = _run_writers(address)
        _check(address, filled, logged)
    finally:
        with Neo4jStore(namespace=namespace) as kb:
            kb.clear()

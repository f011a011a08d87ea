"""Backends the store contract runs over.

A backend is a factory returning an empty store; every contract test runs over each of them.
The Neo4j backend gives each test its own namespace on the shared test server and deletes it
afterwards; its tests carry the ``neo4j`` marker and need the server (see
``tests/neo4j_fixtures.py``). The file backend gets a new file in a temporary folder.
"""

from __future__ import annotations

import tempfile
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from kg.store import KnowledgeBase, MemoryStore
from kg.store.neo4j import Neo4jStore
from kg.store.rdf import RdfStore
from kg.store.sqlite import SqliteStore


def temporary_neo4j_store() -> Neo4jStore:
    """A Neo4j store in a fresh namespace (the caller clears it)."""
    return Neo4jStore(namespace=f"test-{uuid.uuid4().hex[:12]}")


def temporary_file_store() -> SqliteStore:
    """A file store in a new temporary folder (removed with the folder by the caller)."""
    return SqliteStore(Path(tempfile.mkdtemp(prefix="skillkg-kb-")) / "kb.sqlite")


BACKENDS: dict[str, Callable[[], KnowledgeBase]] = {
    "memory": MemoryStore,
    "file": temporary_file_store,
    "neo4j": temporary_neo4j_store,
    "rdf": RdfStore,
}
#: Backends that need a server, with the marker their tests carry.
SERVER_BACKENDS: dict[str, pytest.MarkDecorator] = {"neo4j": pytest.mark.neo4j}


@pytest.fixture(
    params=[pytest.param(name, marks=SERVER_BACKENDS.get(name, ())) for name in sorted(BACKENDS)]
)
def empty_kb(request: pytest.FixtureRequest) -> Iterator[KnowledgeBase]:
    """An empty store of each backend (server backends fail or skip as the neo4j tests do)."""
    if request.param in SERVER_BACKENDS:
        request.getfixturevalue("neo4j_settings")
    kb = BACKENDS[request.param]()
    try:
        yield kb
    finally:
        if isinstance(kb, Neo4jStore):
            kb.clear()
        kb.close()
        if isinstance(kb, SqliteStore):
            for path in kb.path.parent.iterdir():
                path.unlink()
            kb.path.parent.rmdir()

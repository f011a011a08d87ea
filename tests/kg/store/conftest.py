"""Backends the store contract runs over.

A backend is a factory returning an empty store. The Neo4j backend joins this list in its own
issue; every contract test then runs over both.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import pytest

from kg.store import KnowledgeBase, MemoryStore

BACKENDS: dict[str, Callable[[], KnowledgeBase]] = {"memory": MemoryStore}


@pytest.fixture(params=sorted(BACKENDS))
def empty_kb(request: pytest.FixtureRequest) -> Iterator[KnowledgeBase]:
    """An empty store of each backend."""
    kb = BACKENDS[request.param]()
    yield kb
    kb.close()

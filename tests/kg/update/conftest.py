"""Stores the update tests run over: the embedded store, RDF and (marked ``neo4j``) Neo4j."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from kg.store import KnowledgeBase
from kg.store.neo4j import Neo4jStore
from tests.kg.store.conftest import BACKENDS, SERVER_BACKENDS


@pytest.fixture(
    params=[pytest.param(name, marks=SERVER_BACKENDS.get(name, ())) for name in sorted(BACKENDS)]
)
def any_kb(request: pytest.FixtureRequest) -> Iterator[KnowledgeBase]:
    """An empty store of each backend (Neo4j in a fresh namespace, cleared afterwards)."""
    if request.param in SERVER_BACKENDS:
        request.getfixturevalue("neo4j_settings")
    kb = BACKENDS[request.param]()
    try:
        yield kb
    finally:
        if isinstance(kb, Neo4jStore):
            kb.clear()
        kb.close()


@pytest.fixture(scope="session")
def wordnet():
    """The installed WordNet; fails in CI (``.ci/run`` installs it), skips elsewhere."""
    import os

    from kg.update.wordnet import default_wordnet

    found = default_wordnet()
    if found is None:
        message = "WordNet is not installed: apt-get install wordnet-base"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    return found

"""Fixtures of the tests that need a running Neo4j server (registered in tests/conftest.py).

Tests that need Neo4j are marked ``@pytest.mark.neo4j`` and take :func:`neo4j_settings` (or
:func:`neo4j_driver`). Where to connect comes from ``SKILLKG_NEO4J_URI`` / ``_USER`` /
``_PASSWORD``, else from the test server started with ``skillkg kb neo4j start``; once it
answers, the fixture sets the three variables for the rest of the session, so that stores the
tests open without settings (and the processes they start) reach the same server. When no server
answers, the tests fail, so that CI can never pass by skipping them; set
``SKILLKG_ALLOW_NO_NEO4J=1`` to skip them instead on a machine without Neo4j.
"""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest
from neo4j import Driver, GraphDatabase

from kg.neo4j_server import (
    BoltAuthError,
    BoltUnavailableError,
    ConnectionSettings,
    check_bolt,
    connection_settings,
)
from kg.store.neo4j_settings import ENV_PASSWORD, ENV_URI, ENV_USER

ALLOW_NO_NEO4J = "SKILLKG_ALLOW_NO_NEO4J"


@pytest.fixture(scope="session")
def neo4j_settings() -> Iterator[ConnectionSettings]:
    """Connection settings of a Neo4j server that answers Bolt with them."""
    settings = connection_settings()
    where = f"{settings.uri} (settings from {settings.source})"
    try:
        check_bolt(settings.uri, settings.user, settings.password, timeout_s=5.0)
        patch = pytest.MonkeyPatch()
        patch.setenv(ENV_URI, settings.uri)
        patch.setenv(ENV_USER, settings.user)
        patch.setenv(ENV_PASSWORD, settings.password or "")
        yield settings
        patch.undo()
        return
    except BoltAuthError as e:
        # A server answers: wrong credentials are a configuration error, never a skip.
        refused = f"{e}; check SKILLKG_NEO4J_USER / SKILLKG_NEO4J_PASSWORD ({where})"
    except BoltUnavailableError as e:
        refused = None
        cause = " ".join(str(e.__cause__ or e).split())
    # Outside the except blocks, so that pytest shows the message, not a chain of tracebacks.
    if refused is not None:
        pytest.fail(refused, pytrace=False)
    if os.environ.get(ALLOW_NO_NEO4J) == "1":
        pytest.skip(f"no Neo4j server answers at {where}; {ALLOW_NO_NEO4J}=1 skips")
    pytest.fail(
        f"no Neo4j server answers at {where}; start one with `skillkg kb neo4j start` "
        f"(or set {ALLOW_NO_NEO4J}=1 to skip locally). Cause: {cause}",
        pytrace=False,
    )


@pytest.fixture(scope="session")
def neo4j_driver(neo4j_settings: ConnectionSettings) -> Iterator[Driver]:
    """A driver connected to the server of :func:`neo4j_settings`, closed after the session."""
    with GraphDatabase.driver(neo4j_settings.uri, auth=neo4j_settings.auth) as driver:
        yield driver

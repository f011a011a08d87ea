"""Fixtures of the tests that need the SPARQL test server (registered in tests/conftest.py).

Tests that need it are marked ``@pytest.mark.sparql`` and take :func:`sparql_endpoint`: the
URL from ``SKILLKG_SPARQL_ENDPOINT``, else the dev server started with
``python -m kg.sparql_server start``. When none answers the tests fail, so that CI can never
pass by skipping them; ``SKILLKG_ALLOW_NO_SPARQL=1`` skips them instead on a machine without
the server.
"""

from __future__ import annotations

import os

import pytest

from kg.sparql_server import endpoint_url, probe

ALLOW_NO_SPARQL = "SKILLKG_ALLOW_NO_SPARQL"


@pytest.fixture(scope="session")
def sparql_endpoint() -> str:
    """The URL of a SPARQL endpoint that answers (the loopback stand-in for DBpedia)."""
    url = endpoint_url()
    if url is not None and probe(url, timeout_s=5.0):
        return url
    where = url or "no SKILLKG_SPARQL_ENDPOINT and no running dev server"
    if os.environ.get(ALLOW_NO_SPARQL) == "1":
        pytest.skip(f"no SPARQL endpoint answers ({where}); {ALLOW_NO_SPARQL}=1 skips")
    pytest.fail(
        f"no SPARQL endpoint answers ({where}); start one with `python -m kg.sparql_server "
        f"start` (or set {ALLOW_NO_SPARQL}=1 to skip locally)",
        pytrace=False,
    )

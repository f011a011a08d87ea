"""The SPARQL dev server's life cycle: start, refuse a second start, status, stop, stale state."""

from __future__ import annotations

import json
import socket
import urllib.parse
import urllib.request

import pytest

from kg.sparql_server import server
from kg.sparql_server.paths import ServerPaths

pytestmark = pytest.mark.skillkg_data


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _select(endpoint: str, query: str) -> list[dict]:
    url = endpoint + "?" + urllib.parse.urlencode({"query": query})
    request = urllib.request.Request(url, headers={"Accept": "application/sparql-results+json"})
    with urllib.request.urlopen(request, timeout=5) as response:
        return json.loads(response.read())["results"]["bindings"]


@pytest.fixture(scope="module")
def running(tmp_path_factory, skillkg_root):
    cache = tmp_path_factory.mktemp("sparql-cache")
    info = server.start(
        _free_port(), skillkg_root, cache_dir=cache, include_wordnet=False, log=lambda _: None
    )
    yield cache, info
    server.stop(cache, log=lambda _: None)


def test_start_serves_the_sparql_protocol_on_loopback(running):
    _, info = running
    assert info.ready and info.endpoint.startswith("http://127.0.0.1:")
    rows = _select(
        info.endpoint,
        "SELECT ?o WHERE { <http://dbpedia.org/resource/Salt> "
        "<http://purl.org/linguistics/gold/hypernym> ?o }",
    )
    assert [r["o"]["value"] for r in rows] == ["http://dbpedia.org/resource/Mineral"]
    assert info.contents["missed"] == 122 and info.contents["wordnet"] == 0


def test_a_second_start_is_refused(running, skillkg_root):
    cache, info = running
    with pytest.raises(server.AlreadyRunningError, match="already running"):
        server.start(_free_port(), skillkg_root, cache_dir=cache, include_wordnet=False)
    assert server.status(cache).pid == info.pid


def test_status_reports_a_live_server(running):
    cache, info = running
    status = server.status(cache)
    assert status is not None and status.ready and status.endpoint == info.endpoint


def test_stale_state_is_removed(tmp_path):
    paths = ServerPaths.for_cache(tmp_path)
    paths.root.mkdir(parents=True)
    stale = {
        "pid": 2**22 + 17,  # no such process
        "port": 1,
        "endpoint": "http://127.0.0.1:1/query",
        "store": str(tmp_path / "x"),
        "digest": "0",
        "log_file": "",
        "started_at": "",
        "contents": {},
    }
    paths.state_file.write_text(json.dumps(stale))
    assert server.status(tmp_path) is None
    assert not paths.state_file.exists()


def test_a_taken_port_is_refused(tmp_path, skillkg_root):
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        port = sock.getsockname()[1]
        with pytest.raises(server.SparqlServerError, match="already in use"):
            server.start(port, skillkg_root, cache_dir=tmp_path, include_wordnet=False)


def test_stop_without_server_is_a_no_op(tmp_path):
    assert server.stop(tmp_path, log=lambda _: None) is None

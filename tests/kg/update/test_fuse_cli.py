"""``skillkg kb fuse``: exit codes, the endpoint-down error, a run against the SPARQL server."""

from __future__ import annotations

import json
import socket
import time

import pytest
from typer.testing import CliRunner

from kg.cli import kb_app

runner = CliRunner()


def _closed_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def test_an_endpoint_that_is_down_exits_2_within_seconds():
    begin = time.monotonic()
    result = runner.invoke(kb_app, ["fuse", "--endpoint", f"http://127.0.0.1:{_closed_port()}/q"])
    assert result.exit_code == 2
    assert "no SPARQL endpoint answers" in result.output
    assert time.monotonic() - begin < 5.0


def test_bad_options_exit_2():
    result = runner.invoke(
        kb_app, ["fuse", "--endpoint", "http://127.0.0.1:1/q", "--method", "magic"]
    )
    assert result.exit_code == 2
    result = runner.invoke(kb_app, ["fuse", "--endpoint", "nonsense"])
    assert result.exit_code == 2 and "not a SPARQL endpoint URL" in result.output


@pytest.mark.sparql
@pytest.mark.skillkg_data
def test_fuse_into_skillkg_in_memory(sparql_endpoint, skillkg_root, tmp_path):
    report = tmp_path / "fuse.json"
    result = runner.invoke(
        kb_app,
        [
            "fuse",
            "--endpoint",
            sparql_endpoint,
            "--data",
            str(skillkg_root),
            "--method",
            "string",
            "--report",
            str(report),
        ],
    )
    assert result.exit_code == 0, result.output
    assert "486 found by string matching, 122 missed" in result.output
    written = json.loads(report.read_text())
    assert written["plan"]["aligned"] > 0 and written["result"]["triples"]
    assert not written["result"]["rejected"]


@pytest.mark.sparql
@pytest.mark.skillkg_data
def test_fuse_dry_run_with_the_knowledge_aligner(sparql_endpoint, skillkg_root, tmp_path):
    report = tmp_path / "fuse.json"
    args = ["fuse", "--endpoint", sparql_endpoint, "--data", str(skillkg_root)]
    result = runner.invoke(
        kb_app, [*args, "--method", "knowledge", "--dry-run", "--report", str(report)]
    )
    assert result.exit_code == 0, result.output
    written = json.loads(report.read_text())
    assert written["result"] is None and written["plan"]["aligned"] > 0
    aligned = {a["name"]: a["aligned_to"] for a in written["plan"]["alignments"]}
    assert aligned["bottled_soy_sauce.o"] == "soy_sauce.o"


@pytest.mark.sparql
@pytest.mark.skillkg_data
def test_fuse_into_a_sqlite_file_by_address(sparql_endpoint, tmp_path):
    from kg.makedrink import build_make_drink_kb
    from kg.store.sqlite import SqliteStore
    from kg.update import triple_provenance

    target = tmp_path / "kb.sqlite"
    with SqliteStore(target) as store:
        store.add(build_make_drink_kb().entities(), build_make_drink_kb().triples())
        before = set(store.triples())
    args = ["fuse", "--endpoint", sparql_endpoint, "--kb", str(target), "--method", "string"]
    result = runner.invoke(kb_app, args)
    assert result.exit_code == 0, result.output
    assert "nothing persists" not in result.output
    with SqliteStore(target) as store:
        fused = set(store.triples()) - before
        assert fused and all(t.relation in ("hypernym", "ingredient", "typeof") for t in fused)
        record = triple_provenance(store, next(iter(sorted(fused))))[0].provenance
        assert record.extractor.startswith("fusion.")
    unknown = runner.invoke(kb_app, ["fuse", "--endpoint", sparql_endpoint, "--kb", "ftp://x"])
    assert unknown.exit_code == 2 and "accepted" in unknown.output

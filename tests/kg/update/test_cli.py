"""``skillkg kb update --howto``: exit codes, what is written where, and nothing half-written."""

from __future__ import annotations

import json
import uuid

import pytest
from typer.testing import CliRunner

from benchmarks.cli import app
from kg.makedrink import build_make_drink_kb
from kg.store.neo4j import Neo4jStore
from kg.store.rdf import RdfStore
from kg.update.corpus import corpus_paths
from tests.kg.update.llm_server import recorded, serve

pytestmark = pytest.mark.usefixtures("wordnet")
runner = CliRunner()
COLA = "# How to Pour Cola\n1. Pick up the can of cola.\n2. Tip it into the cup.\n3. Put it back.\n"


def _file(tmp_path, text, name="howto.md"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_update_of_the_embedded_store(tmp_path):
    result = runner.invoke(
        app, ["kb", "update", "--howto", _file(tmp_path, COLA), "--format", "json"]
    )
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report["task"] == "Pour_Cola.t"
    assert report["sequence"][1] == "pour(ur5.i, soda_a.o, into cup.o)"
    assert len(report["update"]["triples"]) == 3 * 5 + 2 + 2


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("# How to do nothing\n", "no steps"),
        ("# How to Fill a Teapot\n1. Pour the water into the teapot.\n", "teapot.o"),
        ("# How to Relax\n1. Enjoy the moment.\n", "no step could be read"),
    ],
)
def test_bad_input_exits_2_with_the_reason(tmp_path, text, message):
    result = runner.invoke(app, ["kb", "update", "--howto", _file(tmp_path, text)])
    assert result.exit_code == 2
    assert message in result.output and "Traceback" not in result.output


def test_bad_options_exit_2(tmp_path):
    path = _file(tmp_path, COLA)
    assert runner.invoke(app, ["kb", "update", "--howto", path, "--extractor", "x"]).exit_code == 2
    assert runner.invoke(app, ["kb", "update", "--howto", path, "--kb", "x.db"]).exit_code == 2
    missing = runner.invoke(app, ["kb", "update", "--howto", str(tmp_path / "none.md")])
    assert missing.exit_code == 2 and "no how-to file" in missing.output


def test_a_store_that_is_down_exits_2(tmp_path):
    import socket

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    args = ["kb", "update", "--howto", _file(tmp_path, COLA), "--kb", f"bolt://127.0.0.1:{port}"]
    result = runner.invoke(app, args)
    assert result.exit_code == 2 and "Traceback" not in result.output


def test_llm_extractor_from_the_cli(tmp_path):
    path = _file(tmp_path, COLA)
    with serve(recorded("pour_cola")) as server:
        args = [
            "kb",
            "update",
            "--howto",
            path,
            "--extractor",
            "llm",
            "--llm-url",
            server.url,
            "--llm-model",
            "recorded",
            "--format",
            "json",
        ]
        result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["extractor"] == "llm:recorded"
    with serve([(503, "down")] * 4) as server:
        args[7] = server.url
        result = runner.invoke(app, args)
    assert result.exit_code == 2 and "HTTP 503" in result.output


def test_update_of_a_turtle_file_and_nothing_written_on_failure(tmp_path):
    target = tmp_path / "kb.ttl"
    RdfStore.from_knowledge_base(build_make_drink_kb()).serialize(target)
    before = target.read_bytes()
    bad = _file(tmp_path, "# How to Fill a Teapot\n1. Pour the water into the teapot.\n", "bad.md")
    assert runner.invoke(app, ["kb", "update", "--howto", bad, "--kb", str(target)]).exit_code == 2
    assert target.read_bytes() == before
    path = str(corpus_paths()[0])  # a catalogue prior already has its sequence: refused
    assert runner.invoke(app, ["kb", "update", "--howto", path, "--kb", str(target)]).exit_code == 2
    good = _file(tmp_path, COLA)
    result = runner.invoke(app, ["kb", "update", "--howto", good, "--kb", str(target)])
    assert result.exit_code == 0, result.output
    store = RdfStore()
    store.graph.parse(target, format="turtle")
    assert len(store.action_sequence("Pour_Cola.t")) == 3


@pytest.mark.neo4j
def test_update_into_neo4j_all_or_nothing(neo4j_settings, tmp_path):
    namespace = f"test-update-{uuid.uuid4().hex[:8]}"
    store = Neo4jStore(namespace=namespace)
    try:
        store.import_batches(build_make_drink_kb().entities(), build_make_drink_kb().triples())
        before = store.stats()
        address = f"{neo4j_settings.uri}?namespace={namespace}"
        bad = _file(tmp_path, "# How to Fill a Teapot\n1. Pour the water into the teapot.\n")
        assert runner.invoke(app, ["kb", "update", "--howto", bad, "--kb", address]).exit_code == 2
        assert store.stats() == before
        good = _file(tmp_path, COLA, "cola.md")
        result = runner.invoke(app, ["kb", "update", "--howto", good, "--kb", address])
        assert result.exit_code == 0, result.output
        assert [s.concept for s in store.action_sequence("Pour_Cola.t")] == [
            "pick.a",
            "pour.a",
            "place.a",
        ]
        record = json.loads(store.get_entity("Pour_Cola.t").properties["provenance"][0])
        assert record["source"] == f"howto:{good}"
    finally:
        store.clear()
        store.close()

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from benchmarks.cli import app
from benchmarks.speed import kb_query
from kg.datasets import load_skillkg
from kg.store import MemoryStore

runner = CliRunner()


@pytest.fixture(scope="module")
def meta_kb(skillkg_root: Path) -> MemoryStore:
    return load_skillkg(skillkg_root, variant="meta").to_knowledge_base(MemoryStore())


def test_sampled_queries_exist_and_repeat(meta_kb: MemoryStore) -> None:
    first = kb_query.sample_queries(meta_kb, 4, 50, seed=1)
    again = kb_query.sample_queries(meta_kb, 4, 50, seed=1)
    other = kb_query.sample_queries(meta_kb, 4, 50, seed=2)
    assert first == again and first != other
    assert len(first) == 50 and all(len(q.relations) == 4 for q in first)
    assert all(meta_kb.follow(q.start, q.relations) for q in first)  # every path exists


def test_benchmark_report(skillkg_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "kb_query.json"
    args = ["--depths", "1-3", "--queries", "30", "--repeats", "2", "--data", str(skillkg_root)]
    result = runner.invoke(app, ["bench", "kb-query", *args, "--out", str(out)])
    assert result.exit_code == 0, result.output
    report = json.loads(out.read_text())
    assert out.with_suffix(".png").stat().st_size > 0
    assert "| memory | path | 1 |" in out.with_suffix(".md").read_text()
    rows = report["results"]["memory"]
    assert [(r["kind"], r["depth"]) for r in rows] == [
        ("path", 1), ("path", 2), ("path", 3), ("reach", 1), ("reach", 2), ("reach", 3)
    ]  # fmt: skip
    assert all(r["runs"] == 60 and 0 < r["p50_us"] <= r["p99_us"] for r in rows)
    reach = [r["mean_results"] for r in rows if r["kind"] == "reach"]
    assert reach == sorted(reach) and reach[0] > 1  # the reached set grows with the depth
    assert report["entities"] == 3064 and report["triples"] == 13148


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--backends", "oracle-db"], "unknown backend 'oracle-db'; use memory, file, neo4j, rdf"),
        (["--kinds", "teleport"], "unknown query kind 'teleport'; use path, reach"),
        (["--depths", "0-2"], "depths must be positive integers"),
        (["--depths", "one"], "--depths"),
        (["--dataset", "wikidata"], "unknown dataset 'wikidata'"),
        (["--queries", "0"], "--queries"),
    ],
)
def test_bad_arguments(args: list[str], message: str) -> None:
    result = runner.invoke(app, ["bench", "kb-query", *args])
    assert result.exit_code == 2
    assert message in " ".join(result.output.replace("│", " ").split())


def test_depths_are_parsed() -> None:
    with pytest.raises(ValueError, match="positive"):
        kb_query.parse_depths("0-2")
    assert kb_query.parse_depths("1-3,6") == [1, 2, 3, 6]


@pytest.mark.neo4j
def test_three_backends_give_the_same_answers(meta_kb: MemoryStore, neo4j_settings: object) -> None:
    queries = kb_query.sample_queries(meta_kb, 3, 40, seed=3)
    for name in ("neo4j", "rdf"):
        other = kb_query.BACKENDS[name](meta_kb)
        try:
            for query in queries:
                assert other.follow(query.start, query.relations) == meta_kb.follow(
                    query.start, query.relations
                )
        finally:
            getattr(other, "clear", lambda: None)()
            other.close()

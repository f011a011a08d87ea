"""``skillkg bench alignment`` on a small LINE-BFS budget: report, Markdown, plot."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from benchmarks.bench_cli import bench_app

pytestmark = pytest.mark.skillkg_data


def test_alignment_benchmark_writes_its_report(skillkg_root, tmp_path, one_thread):
    out = tmp_path / "alignment.json"
    args = ["alignment", "--seeds", "1", "--depths", "1", "--samples", "20000", "--dim", "16"]
    result = CliRunner().invoke(bench_app, [*args, "--data", str(skillkg_root), "--out", str(out)])
    assert result.exit_code == 0, result.output
    report = json.loads(out.read_text())
    assert out.with_suffix(".md").read_text().startswith("# Entity alignment")
    assert out.with_suffix(".png").stat().st_size > 10_000
    for section in ("synthetic", "gold"):
        for method in ("string", "line-bfs", "combined", "knowledge"):
            entry = report[section]["methods"][method]
            for key in ("hits_at_1", "hits_at_10", "mrr", "precision", "recall", "f1"):
                assert 0.0 <= entry[key]["mean"] <= 1.0
                if key != "mrr" and key != "hits_at_10":
                    assert 0.0 <= entry[f"valid_{key}"]["mean"] <= 1.0
            assert len(entry["curve_seed0"]["f1"]) == 101
        knowledge = report[section]["methods"]["knowledge"]
        model = knowledge["models"][0]
        assert model["l2"] in (0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0)
        assert ("line-bfs" in model["features"]) == knowledge["line_bfs_used"][0]
        assert knowledge["threshold"]["values"][0] == pytest.approx(model["threshold"])
    gold_model = report["gold"]["methods"]["knowledge"]["models"][0]
    assert "description" in gold_model["features"]  # the gold task has descriptions
    assert "description" not in report["synthetic"]["methods"]["knowledge"]["models"][0]["features"]
    assert report["gold"]["methods"]["combined"]["weight"][0] in (
        0.1,
        0.2,
        0.3,
        0.4,
        0.5,
        0.6,
        0.7,
        0.8,
        0.9,
    )
    assert report["goals"]["gold_f1"]["goal"] == 0.8
    assert "--out" in report["command"]


def test_bad_depths_exit_2():
    result = CliRunner().invoke(bench_app, ["alignment", "--depths", "one"])
    assert result.exit_code == 2


def test_quick_run_never_writes_reference_results():
    from benchmarks.common.runs import reference_results

    out = reference_results() / "alignment" / "alignment.json"
    result = CliRunner().invoke(bench_app, ["alignment", "--quick", "--out", str(out)])
    assert result.exit_code == 2
    assert "smoke test" in result.output


def test_fusion_defaults_follow_the_majority_of_seeds():
    from benchmarks.alignment import _fusion_defaults

    models = [{"features": ["string", "line-bfs"], "threshold": 0.3 + k / 10} for k in range(3)]
    chosen = {
        "threshold": {"mean": 0.4},
        "depth": [2, 2, 1],
        "models": models,
        "line_bfs_used": [True, False, False],
    }
    out = _fusion_defaults("knowledge", chosen)
    assert out["model_seed"] == 1 and out["model"] is models[1]
    assert out["threshold"] == 0.4 and out["depth"] is None  # seed 1's; no LINE-BFS
    chosen["line_bfs_used"] = [False, True, True]
    out = _fusion_defaults("knowledge", chosen)
    assert out["model_seed"] == 1 and out["depth"] == 2
    plain = _fusion_defaults("combined", {"threshold": {"mean": 0.504}, "weight": [0.2, 0.3, 0.2]})
    assert plain == plain | {"method": "combined", "threshold": 0.5, "weight": 0.2}
    assert "model" not in plain

from __future__ import annotations

import json
import re
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from benchmarks.cli import app
from benchmarks.link_prediction import (
    aggregate,
    index_split,
    load_split,
    markdown_table,
    run_benchmark,
)

pytestmark = pytest.mark.usefixtures("one_thread")


def _frame(rows: list[tuple[str, str, str]]) -> pd.DataFrame:
    return pd.DataFrame(rows, columns=["head", "relation", "tail"])


def test_index_split_dedups_and_counts_unseen() -> None:
    train = _frame([("a.o", "on", "b.o"), ("a.o", "on", "b.o"), ("b.o", "in", "c.o")])
    valid = _frame([("a.o", "in", "c.o")])
    test = _frame([("d.o", "on", "a.o")])
    ids = index_split("toy", train, valid, test)
    assert ids.entities == ("a.o", "b.o", "c.o", "d.o") and ids.relations == ("in", "on")
    assert ids.train.tolist() == [[0, 1, 1], [1, 0, 2]]
    assert ids.unseen == {"valid": 0, "test": 1}
    assert set(ids.checksums) == {"train", "valid", "test"}
    with pytest.raises(ValueError, match="test split is empty"):
        index_split("toy", train, valid, _frame([]))


def test_paper_and_clean_splits(skillkg_root: Path) -> None:
    paper = load_split("paper", skillkg_root)
    assert tuple(int(getattr(paper, s).shape[0]) for s in ("train", "valid", "test")) == (
        3767,
        512,
        498,
    )
    assert paper.unseen["test"] > 0  # the published split has test entities unseen in train
    clean = load_split("clean", skillkg_root)
    assert clean.unseen == {"valid": 0, "test": 0}
    assert len(clean.relations) == 18


def test_make_drink_split_is_leakage_free() -> None:
    ids = load_split("", make_drink=True)
    train = {tuple(t) for t in ids.train.tolist()}
    assert not train & {tuple(t) for t in ids.test.tolist()}
    assert ids.unseen == {"valid": 0, "test": 0}


def test_aggregate_and_table() -> None:
    def run(mrr: float) -> dict:
        both = {"mrr": mrr, "hits_at_1": mrr, "hits_at_3": mrr, "hits_at_10": mrr, "mr": 2.0}
        return {"filtered": {"both": both}, "raw": {"both": both}, "train_seconds": 1.0}

    summary = aggregate([run(0.5), run(0.7)])
    assert summary["filtered/mrr"]["mean"] == pytest.approx(0.6)
    assert summary["filtered/mrr"]["std"] == pytest.approx(0.1414, abs=1e-3)
    report = {
        "split": "toy",
        "entities": 4,
        "triples": {"train": 2, "valid": 1, "test": 1},
        "agents": {"transe": {"summary": summary}},
    }
    table = markdown_table(report)
    assert "| transe | 60.00 ± 14.14 |" in table and "41.29" in table


def _figures(report: dict) -> list:
    """Every figure of a report that must not depend on the machine (not the seconds)."""
    out = []
    for agent, entry in report["agents"].items():
        for run in entry["runs"]:
            curve = [(r["epoch"], r["loss"], r["valid_mrr"]) for r in run["history"]["records"]]
            out.append((agent, run["seed"], run["filtered"], run["raw"], curve, run["stopped"]))
    return out


@pytest.fixture(scope="module")
def short_report() -> dict:
    """DistMult on the make-drink split, 2 seeds, a 12-epoch budget (a few seconds)."""
    return run_benchmark("", ("distmult",), 2, make_drink=True, progress=lambda _: None, epochs=12)


def test_the_same_seeds_give_the_same_figures_in_one_process_or_two(short_report: dict) -> None:
    again = run_benchmark("", ("distmult",), 2, make_drink=True, progress=lambda _: None,
                          workers=2, epochs=12)  # fmt: skip
    assert _figures(again) == _figures(short_report)
    assert _figures(short_report)[0] != _figures(short_report)[1]  # the seeds differ


def test_report_states_budgets_and_their_selection(short_report: dict) -> None:
    entry = short_report["agents"]["distmult"]
    budget = entry["budget"]
    assert budget["epochs"] == 12 and entry["config"]["epochs"] == 12
    assert budget["stopped"] == {"epochs": 2} and budget["safety_net_fired"] == 0
    assert "link-prediction-budget" in budget["selection"]
    assert "overridden to 12" in short_report["budgets"]
    assert all(run["epochs_run"] == 12 for run in entry["runs"])
    assert "validation triples" in short_report["hyperparameters"]
    table = markdown_table(short_report)
    assert "| 12 (12) |" in table and "safety net fired in no run" in table


def test_a_fired_safety_net_is_reported(short_report: dict) -> None:
    report = json.loads(json.dumps(short_report))
    report["agents"]["distmult"]["budget"]["safety_net_fired"] = 1
    assert "safety net fired for distmult (1 run(s))" in markdown_table(report)


def test_command_writes_json_table_and_plot(tmp_path: Path) -> None:
    out = tmp_path / "lp.json"
    args = ["bench", "link-prediction", "--make-drink", "--agents", "distmult", "--seeds", "1",
            "--epochs", "3", "--out", str(out)]  # fmt: skip
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    assert json.loads(out.read_text())["agents"]["distmult"]["budget"]["epochs"] == 3
    assert out.with_suffix(".md").is_file() and out.with_suffix(".png").is_file()


def test_command_bad_input_exits_2_without_writing(tmp_path: Path) -> None:
    out = tmp_path / "lp.json"
    result = CliRunner().invoke(app, ["bench", "link-prediction", "--make-drink", "--agents",
                                      "conve", "--out", str(out)])  # fmt: skip
    text = " ".join(re.sub(r"[│╭╮╰╯─]", " ", result.output).split())
    assert result.exit_code == 2 and "unknown agent 'conve'" in text, text
    assert not out.exists()

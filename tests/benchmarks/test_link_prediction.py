from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from benchmarks.link_prediction import aggregate, index_split, load_split, markdown_table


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

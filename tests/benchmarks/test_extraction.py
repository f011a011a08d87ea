"""``skillkg bench extraction``: wikiHow-FG scoring by token position, report layout, the loop."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from benchmarks.cli import app
from benchmarks.extraction import run
from benchmarks.extraction_wikihow import first_word_predictor, rules_predictor, score_articles
from kg.update.wikihow_fg import gold_actions, gold_pairs, load_articles, raw_actions
from tests.kg.update.conftest import wordnet  # noqa: F401 - the fixture (fails in CI if absent)

pytestmark = pytest.mark.usefixtures("wordnet")


def _tokens(step, words, tags):
    return [
        {"token_id": f"{step}-0-{i}", "token": w, "ne_tag": t}
        for i, (w, t) in enumerate(zip(words, tags, strict=True))
    ]


def _corpus(root):
    """Two articles in wikiHow-FG's layout, tags carrying the corpus's B-continuation artefact."""
    tea = {
        "article_id": 1,
        "url": "https://example.org/Make-Green-Tea",
        "steps": [
            _tokens(
                0,
                ["Place", "1", "tea", "bag", "in", "your", "teacup", "."],
                ["Ae-B", "Ae-B", "I-B", "I-I", "O", "O", "T-B", "O"],
            ),
            _tokens(
                1,
                ["Pour", "hot", "water", "into", "the", "cup", "."],
                ["Ae-B", "St-B", "I-B", "O", "O", "T-B", "O"],
            ),
        ],
        "flows": [
            ["0-0-2", "0-0-0", "Targ"],
            ["0-0-6", "0-0-0", "Dest"],
            ["1-0-2", "1-0-0", "Targ"],
            ["1-0-5", "1-0-0", "Dest"],
        ],
    }
    wash = {
        "article_id": 2,
        "url": "https://example.org/Wash-A-Cup",
        "steps": [
            _tokens(
                0,
                ["Rinse", "the", "cup", "and", "dry", "it", "."],
                ["Ae-B", "Ae-B", "I-B", "O", "Ae-B", "I-B", "O"],
            )
        ],
        "flows": [["0-0-2", "0-0-0", "Targ"], ["0-0-5", "0-0-4", "Targ"]],
    }
    for domain, name, article in (
        ("Food", "1_make-green-tea.json", tea),
        ("Home", "2_wash-a-cup.json", wash),
    ):
        folder = root / "data" / domain
        folder.mkdir(parents=True)
        (folder / name).write_text(json.dumps(article))
    return root


def test_gold_skips_the_tag_artefact(tmp_path):
    tea = load_articles(_corpus(tmp_path))[0]
    assert raw_actions(tea) == {"0-0-0", "0-0-1", "1-0-0"}
    assert gold_actions(tea) == {"0-0-0", "1-0-0"}
    assert ("0-0-0", "0-0-6", "Dest") in gold_pairs(tea)
    assert [a.split for a in load_articles(tmp_path)] == ["dev", "dev"]


def test_rules_and_baseline_scores(tmp_path):
    articles = load_articles(_corpus(tmp_path))
    rules = score_articles(articles, rules_predictor())["all"]
    assert rules["actions"]["f1"] == 1.0 and rules["pairs"]["f1"] == 1.0
    baseline = score_articles(articles, first_word_predictor())["all"]
    assert baseline["actions"] == {**baseline["actions"], "precision": 1.0, "recall": 0.75}
    assert baseline["pairs"]["true_positives"] == 2 and baseline["destinations"]["f1"] == 0.0


def test_command_writes_the_report_layout(tmp_path):
    out = tmp_path / "out" / "extraction.json"
    args = ["bench", "extraction", "--wikihow-fg", str(_corpus(tmp_path / "c")), "--out", str(out)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    report = json.loads(out.read_text())
    for block in (report, *report["extractors"].values()):
        for key in ("actions", "pairs"):
            assert set(block[key]) >= {"precision", "recall", "f1"}
    assert set(report["extractors"]) == {"rules", "first_word"}
    assert report["actions"] == report["extractors"]["rules"]["actions"]
    assert report["make_drink"]["rules"]["texts"] == 36
    assert out.with_suffix(".md").is_file() and out.with_suffix(".png").is_file()


def test_a_directory_without_articles_exits_2(tmp_path):
    result = CliRunner().invoke(app, ["bench", "extraction", "--wikihow-fg", str(tmp_path)])
    assert result.exit_code == 2 and "no wikiHow-FG articles" in result.output


def test_llm_scores_beside_the_others(tmp_path):
    from tests.kg.update.llm_server import serve

    answer = {
        "steps": [
            {
                "step": 1,
                "actions": [
                    {"verb": "place", "object": "tea bag", "relation": "in", "target": "teacup"}
                ],
            },
            {
                "step": 2,
                "actions": [
                    {"verb": "pour", "object": "hot water", "relation": "into", "target": "cup"}
                ],
            },
        ]
    }
    wash = {
        "steps": [
            {
                "step": 1,
                "actions": [
                    {"verb": "rinse", "object": "cup", "relation": None, "target": None},
                    {"verb": "dry", "object": "it", "relation": None, "target": None},
                ],
            }
        ]
    }
    replies = [(200, answer), (200, wash)] + [(200, {"steps": []})] * 40
    with serve(replies) as server:
        llm = {"base_url": server.url, "model": "recorded", "max_retries": 0}
        report = run(_corpus(tmp_path), llm=llm)
    scores = report["extractors"]["llm:recorded"]
    assert scores["actions"]["f1"] == 1.0 and scores["pairs"]["recall"] == 1.0


@pytest.mark.skillkg_data
def test_the_loop_closes_in_physics():
    from benchmarks.extraction_physics import run_template
    from kg.update.corpus import corpus_paths

    path = next(p for p in corpus_paths() if p.stem == "Pour_Tea_a")
    result = run_template(str(path), [0])
    assert result["extracted"][0]["success"] == result["catalogue"][0]["success"] is True
    assert result["extracted"][0]["sequence"] == result["catalogue"][0]["sequence"]


def test_rules_beat_the_baseline_on_the_corpus():
    import os

    from tests.conftest import REPO_ROOT

    root = REPO_ROOT.parent / "shared" / "datasets" / "wikihow-fg"
    if not (root / "data").is_dir():
        if os.environ.get("CI"):
            pytest.fail(f"wikiHow-FG not found at {root}")
        pytest.skip(f"wikiHow-FG not found at {root}")
    articles = load_articles(root)
    rules = score_articles(articles, rules_predictor())["all"]
    baseline = score_articles(articles, first_word_predictor())["all"]
    assert len(articles) == 90 and sum(len(a.steps) for a in articles) == 641
    assert rules["actions"]["f1"] > baseline["actions"]["f1"] + 0.05
    assert rules["pairs"]["f1"] > baseline["pairs"]["f1"] + 0.15
    assert 0.55 < baseline["actions_raw_tokens"]["f1"] < 0.65  # the "about 0.60"

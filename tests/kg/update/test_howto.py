"""Reading how-to articles: Markdown and JSON, task names, and the errors of bad files."""

from __future__ import annotations

import json

import pytest

from kg.errors import DataFormatError
from kg.update.howto import parse_json, parse_markdown, read_howto, task_name


def test_markdown_numbered_steps_with_bodies_and_front_matter():
    text = """---
task: Make_Coffee_a
---
# How to Make Instant Coffee

Intro text is not a step.

1. Pick up the spoon.
   Any teaspoon will do.
2) Scoop the granules.
"""
    howto = parse_markdown(text, "coffee.md")
    assert howto.task == "Make_Coffee_a.t" and howto.title == "How to Make Instant Coffee"
    assert [s.headline for s in howto.steps] == ["Pick up the spoon.", "Scoop the granules."]
    assert howto.steps[0].body == "Any teaspoon will do."


def test_markdown_heading_steps():
    howto = parse_markdown("# How to brew green tea\n## Step 1: Boil water\nDetails.\n### Steep")
    assert [s.headline for s in howto.steps] == ["Boil water", "Steep"]
    assert howto.steps[0].body == "Details." and howto.task == "Brew_Green_Tea.t"


def test_json_article(tmp_path):
    path = tmp_path / "tea.json"
    steps = ["Place 1 tea bag in your teacup.", {"headline": "Pour water.", "body": "Hot."}]
    path.write_text(json.dumps({"title": "Make Green Tea", "steps": steps}))
    howto = read_howto(path)
    assert howto.task == "Make_Green_Tea.t" and howto.steps[1].body == "Hot."
    assert howto.source == str(path)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("# How to do nothing\n\nNo list here.", "no steps"),
        ("1. Pick up the spoon.", "no title"),
        ("---\nowner: me\n---\n# T\n1. x", "front matter"),
        ("---\ntask: X\n", "never closed"),
        ("---\ntask: X\n# T\n1. x", "key: value"),
        ("Some text first\n# T\n1. x", "before the title"),
    ],
)
def test_bad_markdown_names_the_problem(text, match):
    with pytest.raises(DataFormatError, match=match):
        parse_markdown(text, "bad.md")


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("{not json", "not valid JSON"),
        ("[]", "JSON object"),
        ('{"title": "T", "steps": []}', "no steps"),
        ('{"title": "T", "steps": [3]}', "step 1 must be"),
        ('{"title": "T", "steps": [""]}', "step 1 has no text"),
        ('{"title": "T", "steps": [{"headline": "x", "body": 1}]}', "'body'"),
    ],
)
def test_bad_json_names_the_problem(text, match):
    with pytest.raises(DataFormatError, match=match):
        parse_json(text, "bad.json")


def test_task_names_follow_skillkg():
    assert task_name("How to Brew Green Tea") == "Brew_Green_Tea.t"
    assert task_name("how to pour a can of cola!") == "Pour_A_Can_Of_Cola.t"
    assert task_name("Make_Coffee_a") == task_name("Make_Coffee_a.t") == "Make_Coffee_a.t"
    with pytest.raises(DataFormatError):
        task_name("???")


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="no how-to file"):
        read_howto(tmp_path / "none.md")

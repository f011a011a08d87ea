from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from kg.cli import kb_app

runner = CliRunner()


def _json(args: list[str]) -> dict:
    result = runner.invoke(kb_app, args)
    assert result.exit_code == 0, result.output
    return json.loads(result.output)


def test_stats_split_json(skillkg_root: Path) -> None:
    stats = _json(["stats", "--data", str(skillkg_root), "--variant", "split", "--format", "json"])
    assert (stats["entities"], stats["relations"]) == (946, 18)
    assert stats["splits"] == {
        "train": {"lines": 9228, "unique": 3767},
        "valid": {"lines": 770, "unique": 512},
        "test": {"lines": 770, "unique": 498},
    }
    assert stats["test_in_train"] == 304
    assert stats["unique_triples"] == 4182


def test_stats_meta_json(skillkg_root: Path) -> None:
    stats = _json(["stats", "--data", str(skillkg_root), "--format", "json"])
    assert (stats["triples"], stats["unique_triples"]) == (13154, 13148)
    assert (stats["entities"], stats["relations"]) == (3064, 18)
    assert stats["by_layer"]["task"] == 317 and stats["by_layer"]["action"] == 2139
    assert stats["by_knowledge_type"]["template"] == 317 + 2080


def test_stats_table(skillkg_root: Path) -> None:
    result = runner.invoke(kb_app, ["stats", "--data", str(skillkg_root / "SkillKG-meta")])
    assert result.exit_code == 0
    assert "13148" in result.output and "by_relation:" in result.output


def test_show_entity(skillkg_root: Path) -> None:
    result = runner.invoke(
        kb_app, ["show", "Brew_Drip_Tea.t", "--data", str(skillkg_root), "--depth", "1"]
    )
    assert result.exit_code == 0, result.output
    assert "Brew_Drip_Tea.t  [task / template]" in result.output
    assert "Brew_Drip_Tea.t --start--> take_P49SL7.a" in result.output


def test_errors_are_clear(skillkg_root: Path, tmp_path: Path) -> None:
    result = runner.invoke(kb_app, ["show", "no_such.o", "--data", str(skillkg_root)])
    assert result.exit_code == 2 and "unknown entity 'no_such.o'" in result.output
    result = runner.invoke(kb_app, ["stats", "--data", str(tmp_path)])
    assert result.exit_code == 2 and str(tmp_path) in result.output
    result = runner.invoke(kb_app, ["stats", "--format", "xml", "--data", str(skillkg_root)])
    assert result.exit_code != 0 and "unknown format" in result.output

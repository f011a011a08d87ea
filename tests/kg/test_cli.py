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


def test_stats_make_drink_json() -> None:
    stats = _json(["stats", "--make-drink", "--format", "json"])
    assert (stats["beverages"], stats["categories"]) == (20, 4)
    assert (stats["templates"], stats["priors"], stats["tests"]) == (36, 9, 27)
    assert stats["oracle_sequence_accuracy"] == 1.0
    assert stats["category_baseline_accuracy"] < 1.0
    assert stats["by_knowledge_type"]["instance"] == 0 and stats["by_layer"]["skill"] == 7


def test_stats_make_drink_fused(skillkg_root: Path) -> None:
    alone = _json(["stats", "--make-drink", "--format", "json"])
    fused = _json(
        ["stats", "--make-drink", "--fuse", "--data", str(skillkg_root), "--format", "json"]
    )
    assert fused["fused_with_skillkg"] is True
    # Shared names (cup.o, kettle.o, pour.a, ...) merge instead of being duplicated.
    assert 3064 < fused["kb_entities"] < 3064 + alone["kb_entities"]
    assert fused["kb_triples"] == 13148 + alone["kb_triples"]


def test_show_make_drink_template() -> None:
    result = runner.invoke(kb_app, ["show", "Pour_Soda_a.t", "--make-drink", "--depth", "1"])
    assert result.exit_code == 0, result.output
    assert "Pour_Soda_a.t --instanceof--> Pour_Drink.t" in result.output


def test_bad_catalogue_is_named(tmp_path: Path) -> None:
    broken = tmp_path / "broken.toml"
    broken.write_text("[meta\nname = 1\n")
    result = runner.invoke(kb_app, ["stats", "--make-drink", "--catalogue", str(broken)])
    assert result.exit_code == 2 and "broken.toml" in result.output


def test_a_bogus_variant_exits_2_without_a_traceback(tmp_path: Path) -> None:
    for command in (["stats"], ["show", "cup.o"]):
        result = runner.invoke(kb_app, [*command, "--data", str(tmp_path), "--variant", "bogus"])
        assert result.exit_code == 2, result.output
        assert (
            "unknown variant 'bogus'" in result.output and "split, meta, skillkg" in result.output
        )
        assert result.exception is None or isinstance(result.exception, SystemExit)


def test_stats_and_show_read_a_store_address(tmp_path: Path) -> None:
    from kg.makedrink import build_make_drink_kb, load_catalogue
    from kg.store import open as open_store

    address = f"sqlite:///{tmp_path / 'kb.sqlite'}"
    with open_store(address) as kb:
        source = build_make_drink_kb(load_catalogue())
        kb.add(source.entities(), source.triples())
        logged = kb.add_instance("Pour_Soda_a.t", {"seed": 0}, {"success": True})
    stats = _json(["stats", "--kb", address, "--format", "json"])
    assert stats["store"] == address and stats["by_knowledge_type"]["instance"] == 4
    shown = runner.invoke(kb_app, ["show", "Pour_Soda_a.t", "--kb", address])
    assert shown.exit_code == 0 and logged.name in shown.output
    hidden = runner.invoke(kb_app, ["show", "Pour_Soda_a.t", "--kb", address, "--no-instances"])
    assert hidden.exit_code == 0 and logged.name not in hidden.output
    bad = runner.invoke(kb_app, ["stats", "--kb", "http://127.0.0.1:7474"])
    assert bad.exit_code == 2 and "unknown knowledge-base address scheme 'http'" in bad.output

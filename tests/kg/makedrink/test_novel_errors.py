"""Bad input to the novel-object generator: the library errors and the CLI's exit code 2."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from kg.datasets.cli import data_app
from kg.errors import DataFormatError, DataNotFoundError
from kg.makedrink import ground_truth
from kg.makedrink.novel import NovelCatalogueError, generate_novel
from kg.makedrink.vocabulary import default_vocabulary_path

from .conftest import edit

runner = CliRunner()


def _run(*args: str):
    return runner.invoke(data_app, ["novel-catalogue", *args])


@pytest.fixture(scope="module")
def vocabulary_text() -> str:
    return default_vocabulary_path().read_text(encoding="utf-8")


def _vocabulary(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "vocabulary.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_cli_writes_what_the_library_makes(tmp_path: Path) -> None:
    out = tmp_path / "sub" / "novel.toml"
    result = _run("--seed", "4", "--beverages", "6", "--level", "partial", "--out", str(out))
    assert result.exit_code == 0, result.output
    assert out.read_text(encoding="utf-8") == generate_novel(4, 6, "partial").text
    assert "6 new beverages" in result.output
    first = out.read_bytes()
    assert (
        _run("--seed", "4", "--beverages", "6", "--level", "partial", "--out", str(out)).exit_code
        == 0
    )
    assert out.read_bytes() == first
    assert sorted(p.name for p in out.parent.iterdir()) == ["novel.toml"]  # no temporary left


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--level", "hard"], "unknown level 'hard'; choose one of recombined, distractors"),
        (["--beverages", "97"], "asked for 97 new beverages, but the vocabulary"),
        (["--beverages", "33", "--level", "distractors"], "names 32 at level 'distractors'"),
        (["--beverages", "0"], "ask for 1 to 96"),
    ],
)
def test_cli_bad_request_exit_2_nothing_written(tmp_path: Path, args, message: str) -> None:
    out = tmp_path / "novel.toml"
    result = _run(*args, "--out", str(out))
    assert result.exit_code == 2
    assert message in result.output
    assert "Traceback" not in result.output
    assert list(tmp_path.iterdir()) == []


def test_cli_failure_keeps_an_existing_file(tmp_path: Path) -> None:
    out = tmp_path / "novel.toml"
    out.write_text("mine", encoding="utf-8")
    assert _run("--level", "nope", "--out", str(out)).exit_code == 2
    assert out.read_text(encoding="utf-8") == "mine"
    assert list(tmp_path.iterdir()) == [out]


def test_cli_out_is_a_directory(tmp_path: Path) -> None:
    result = _run("--out", str(tmp_path))
    assert result.exit_code == 2 and "is a directory" in result.output


def test_base_catalogue_without_a_prior_for_a_task_type(broken, tmp_path: Path) -> None:
    path = broken("[templates.Make_Coffee_a]", 'role = "prior"', 'role = "test"')
    text = path.read_text(encoding="utf-8")
    for name in ("Make_Coffee_b", "Make_Tea_a"):
        text = edit(text, f"[templates.{name}]", 'role = "prior"', 'role = "test"')
    path.write_text(text, encoding="utf-8")
    with pytest.raises(NovelCatalogueError, match="no prior template of task type Make_Drink"):
        generate_novel(0, 5, catalogue=path)
    out = tmp_path / "out.toml"
    result = _run("--catalogue", str(path), "--out", str(out))
    assert result.exit_code == 2 and "no prior template of task type Make_Drink" in result.output
    assert not out.exists()


def test_missing_or_broken_inputs(tmp_path: Path) -> None:
    with pytest.raises(DataNotFoundError, match=r"novel-object vocabulary .* does not exist"):
        generate_novel(0, 5, vocabulary=tmp_path / "none.toml")
    result = _run("--catalogue", str(tmp_path), "--out", str(tmp_path / "x.toml"))
    assert result.exit_code == 2 and "is a directory" in result.output


@pytest.mark.parametrize(
    ("header", "old", "new", "entry", "message"),
    [
        (
            "[packagings.can]",
            "diameter = [0.053, 0.066]",
            "diameter = [0.053, 0.09]",
            "packagings.can",
            "field 'diameter': the largest diameter 0.09 m does not fit the gripper: stroke 0.085",
        ),
        (
            "[packagings.carton]",
            "height = [0.13, 0.19]",
            "height = [0.13, 3.0]",
            "packagings.carton",
            "more than the payload 4.10 kg",
        ),
        (
            "[packagings.jar]",
            'forms = ["powder", "granules", "leaves"]',
            'forms = ["powder", "gel"]',
            "packagings.jar",
            "field 'forms': unknown form 'gel'",
        ),
        (
            "[categories.cocoa]",
            'label = "cocoa"\n',
            "",
            "categories.cocoa",
            "field 'label': a new category needs a label",
        ),
        (
            "[packagings.sachet]",
            'label = "{name} sachet"',
            'label = "sachet"',
            "packagings.sachet",
            "field 'label': expected a pattern with one {name}",
        ),
        (
            "[packagings.tin]",
            "height = [0.085, 0.115]",
            "height = [0.115, 0.085]",
            "packagings.tin",
            "field 'height': expected [min, max] with min <= max",
        ),
    ],
)
def test_bad_vocabulary(tmp_path, vocabulary_text, header, old, new, entry, message) -> None:
    path = _vocabulary(tmp_path, edit(vocabulary_text, header, old, new))
    with pytest.raises(DataFormatError) as info:
        generate_novel(0, 5, vocabulary=path)
    assert info.value.entry == entry and str(path) in str(info.value)
    assert message in str(info.value)
    result = _run("--vocabulary", str(path), "--out", str(tmp_path / "out.toml"))
    assert result.exit_code == 2 and message in result.output
    assert not (tmp_path / "out.toml").exists()


def test_new_packaging_without_its_catalogue_entry(tmp_path, vocabulary_text) -> None:
    pouch = vocabulary_text.replace(
        "[packagings.carton]", POUCH.split("handled_like")[0] + "\n[packagings.carton]"
    )
    path = _vocabulary(tmp_path, pouch)
    with pytest.raises(DataFormatError, match="needs `catalogue`"):
        generate_novel(0, 5, vocabulary=path)


POUCH = """[packagings.pouch]
shape = "box"
width = [0.08, 0.1]
depth = [0.01, 0.02]
height = [0.12, 0.15]
grip = "depth"
fill = 0.7
forms = ["liquid"]
walls = { foil = 0.0001 }
label = "{name} pouch"
handled_like = "carton"

[packagings.pouch.catalogue]
label = "drink pouch"
description = "A flexible drink pouch with a spout."
affords = ["graspable", "pourable"]
"""


def test_a_new_packaging_is_data(tmp_path, vocabulary_text) -> None:
    text = vocabulary_text.replace("[packagings.carton]", POUCH + "\n[packagings.carton]")
    made = generate_novel(0, 30, vocabulary=_vocabulary(tmp_path, text))
    cat = made.catalogue
    assert cat.packagings["pouch"].label == "drink pouch"
    pouches = [cat.beverages[k] for k in made.beverages if cat.beverages[k].packaging == "pouch"]
    assert pouches and all(b.label.endswith(" pouch") for b in pouches)
    # the carton's rules now name the pouch too: its tests are poured like a carton's
    assert "pouch" in cat.rules["Pour_Drink"][0].when.allowed["packaging"]
    assert made.text.count('"carton", "sachet", "pouch"]') == 1  # named once, where carton is
    bev = pouches[0].key
    pour = next(t for t in made.tests if cat.templates[t].beverages == (bev,))
    assert [s.describe() for s in ground_truth(cat, pour)][:2] == [
        f"pick(ur5.i, {bev}.o, from material_area_1.l)",
        f"pour(ur5.i, {bev}.o, into cup.o)",
    ]
    assert "graspable" in cat.affordances_of(f"{bev}.o")

"""Catalogue-loader errors of issue 15: non-UTF-8 files, directories, shadowed rules."""

from __future__ import annotations

from pathlib import Path

import pytest

from kg.errors import DataFormatError, DataNotFoundError
from kg.makedrink import load_catalogue
from kg.makedrink.rule_checks import shadowed_rules


def test_non_utf8_catalogue_names_file_and_line(tmp_path: Path, toml_text: str) -> None:
    path = tmp_path / "latin1.toml"
    text = toml_text.replace('label = "instant coffee granules"', 'label = "café granules"')
    path.write_bytes(text.encode("latin-1"))
    with pytest.raises(DataFormatError) as info:
        load_catalogue(path)
    message = str(info.value)
    assert str(path) in message
    assert (
        "not UTF-8 text: byte 0xe9" in message
        and "save the make-drink catalogue as UTF-8" in message
    )
    line = next(i for i, row in enumerate(text.splitlines(), 1) if "café" in row)
    assert info.value.line == line


def test_byte_order_mark_is_tolerated(tmp_path: Path, toml_text: str) -> None:
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + toml_text.encode("utf-8"))
    assert len(load_catalogue(path).templates) == 36


def test_directory_is_reported_as_a_directory(tmp_path: Path, toml_text: str) -> None:
    with pytest.raises(DataNotFoundError, match=r"catalogue .* is a directory, not a file") as info:
        load_catalogue(tmp_path)
    assert "does not exist" not in str(info.value)
    assert "it holds no .toml file" in str(info.value)
    (tmp_path / "mine.toml").write_text(toml_text, encoding="utf-8")
    with pytest.raises(DataNotFoundError, match=r"it holds mine\.toml"):
        load_catalogue(tmp_path)


def test_packaged_rules_are_all_reachable(catalogue) -> None:
    assert shadowed_rules(catalogue) == []


def _rule_line(path: Path, task_type: str, index: int) -> int:
    lines = path.read_text(encoding="utf-8").splitlines()
    headers = [i for i, row in enumerate(lines, 1) if row == f"[[rules.{task_type}]]"]
    return headers[index]


def test_rule_after_a_catch_all_is_an_error(broken) -> None:
    # a fourth Stir rule after `when = {}`: no beverage can ever reach it
    path = broken(
        "[[rules.Make_Drink]]",
        "[[rules.Make_Drink]]",
        '[[rules.Stir_Drink]]\nwhen = { form = ["powder"] }\nskill = "Swirl_Cup"\n\n'
        "[[rules.Make_Drink]]",
    )
    with pytest.raises(DataFormatError) as info:
        load_catalogue(path)
    error = info.value
    assert error.entry == "rules.Stir_Drink[3]"
    assert "this rule can never apply" in str(error)
    assert "taken by an earlier rule: " in str(error)
    assert "rules.Stir_Drink[2] (always)" in str(error)
    assert error.line == _rule_line(path, "Stir_Drink", 3) + 1  # its `when`


def test_rule_shadowed_by_two_earlier_rules(broken) -> None:
    # jar and tin are split over two earlier rules; a third one for both can never apply
    path = broken(
        "[[rules.Pour_Drink]]",
        'when = { packaging = ["jar", "tin"] }',
        'when = { packaging = ["jar"] }\nskill = "Scoop_Into_Cup"\n\n[[rules.Pour_Drink]]\n'
        'when = { packaging = ["tin"] }\nskill = "Scoop_Into_Cup"\n\n[[rules.Pour_Drink]]\n'
        'when = { packaging = ["jar", "tin"] }',
    )
    with pytest.raises(DataFormatError) as info:
        load_catalogue(path)
    assert info.value.entry == "rules.Pour_Drink[3]"
    assert "earlier rule: rules.Pour_Drink[1] (packaging in {jar}); rules.Pour_Drink[2]" in str(
        info.value
    )


def test_narrower_rule_before_a_broader_one_is_fine(broken) -> None:
    # a rule for one beverage first, then the general rule: both can apply
    path = broken(
        "[[rules.Stir_Drink]]",
        'when = { packaging = ["tea_bag"] }',
        'when = { beverage = ["milk_a"] }\nskill = "Stir_With_Spoon"\n\n[[rules.Stir_Drink]]\n'
        'when = { packaging = ["tea_bag"] }',
    )
    catalogue = load_catalogue(path)
    assert len(catalogue.rules["Stir_Drink"]) == 4


def test_rule_for_values_of_no_beverage_yet_is_fine(broken) -> None:
    # reachable by a beverage the file could add (a sparkling liquid in a carton): accepted
    path = broken(
        "[[rules.Stir_Drink]]",
        'when = { packaging = ["tea_bag"] }',
        'when = { form = ["sparkling_liquid"], packaging = ["carton"] }\nskill = "Swirl_Cup"\n\n'
        '[[rules.Stir_Drink]]\nwhen = { packaging = ["tea_bag"] }',
    )
    assert len(load_catalogue(path).rules["Stir_Drink"]) == 4


def test_rule_no_beverage_can_meet_is_an_error(broken) -> None:
    path = broken(
        "[[rules.Stir_Drink]]",
        'when = { packaging = ["tea_bag"] }',
        'when = { beverage = ["coffee_a"], packaging = ["can"] }\nskill = "Swirl_Cup"\n\n'
        '[[rules.Stir_Drink]]\nwhen = { packaging = ["tea_bag"] }',
    )
    with pytest.raises(DataFormatError, match=r"no beverage meets beverage in \{coffee_a\}"):
        load_catalogue(path)

from __future__ import annotations

import math
import tomllib

import pytest

from kg.makedrink.toml_writer import dumps, value


def test_packaged_catalogue_round_trips(toml_text: str) -> None:
    data = tomllib.loads(toml_text)
    text = dumps(data)
    assert tomllib.loads(text) == data
    assert dumps(tomllib.loads(text)) == text  # a fixed point
    assert "[actions.place.by_complement.in]" in text
    assert "[[rules.Stir_Drink]]\nwhen = {}\n" in text


def test_awkward_values_round_trip() -> None:
    data = {
        "meta": {"quote": 'say "hi" \\ back', "unicode": "café ☕", "tab": "a\tb", "n": -3},
        "entries": {
            "odd key": {"x": 1e-05, "big": 12345678.5, "flag": False, "empty": [], "t": {}},
            "plain": {"nested": {"a": {"b": 1}}, "inline": {"k": [1, 2], "s": "v"}},
        },
        "rules": {"T": [{"when": {}, "skill": "S"}, {"when": {"f": ["a"]}, "skill": "R"}]},
    }
    assert tomllib.loads(dumps(data)) == data


def test_header_and_long_lists() -> None:
    text = dumps({"s": {"facts": [f"fact_number_{i}" for i in range(12)]}}, header=["made", ""])
    assert text.startswith('# made\n#\n\n[s]\nfacts = [\n  "fact_number_0",\n')
    assert tomllib.loads(text)["s"]["facts"][11] == "fact_number_11"


@pytest.mark.parametrize(("item", "error"), [(math.nan, ValueError), (None, TypeError)])
def test_unwritable_values(item: object, error: type[Exception]) -> None:
    with pytest.raises(error, match="TOML writer"):
        value(item)

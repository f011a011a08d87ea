"""The catalogue's container models and form phases: read, defaulted, and checked with the entry."""

from __future__ import annotations

import pytest

from kg.errors import DataFormatError
from kg.makedrink import load_catalogue
from kg.makedrink.builder import make_drink_graph
from kg.makedrink.containers import DEFAULT_CONTAINERS, Container


def test_the_packaged_containers_are_the_defaults(catalogue) -> None:
    for key, packaging in catalogue.packagings.items():
        assert packaging.container == DEFAULT_CONTAINERS[key], key
    assert catalogue.packagings["bottle"].container.neck == 0.7
    assert catalogue.packagings["tea_bag"].container.droppable
    assert not catalogue.packagings["tea_bag"].container.tippable
    phases = {k: (f.phase, f.carbonated) for k, f in catalogue.forms.items()}
    assert phases["sparkling_liquid"] == ("liquid", True)
    assert phases["liquid"] == ("liquid", False) and phases["powder"] == ("powder", False)


def test_container_fields_stay_out_of_the_knowledge_graph(catalogue) -> None:
    entities, _ = make_drink_graph(catalogue)
    props = {e.name: e.properties for e in entities}
    assert "container" not in props["jar.o"] and "body" not in props["jar.o"]
    assert "phase" not in props["powder.o"] and "carbonated" not in props["powder.o"]


def test_a_catalogue_without_the_tables_gets_the_defaults(broken, toml_text) -> None:
    text = toml_text
    for key in DEFAULT_CONTAINERS:
        header = f"[packagings.{key}.container]\n"
        start = text.index(header)
        end = text.index("\n\n", start)
        text = text[:start] + text[end + 2 :]
    for line in ('phase = "powder"\n', 'phase = "liquid"\n', "carbonated = false\n"):
        text = text.replace(line, "")
    text = text.replace("carbonated = true\n", "")
    cat = load_catalogue(broken(text=text))
    assert {k: p.container for k, p in cat.packagings.items()} == DEFAULT_CONTAINERS
    assert cat.forms["sparkling_liquid"].carbonated and cat.forms["liquid"].phase == "liquid"


def test_a_new_packaging_is_described_by_its_table(broken, toml_text) -> None:
    table = (
        '[packagings.pouch]\nlabel = "drink pouch"\naffords = ["graspable", "pourable"]\n\n'
        '[packagings.pouch.container]\nbody = "box"\nwall = 0.002\nopening = 0.3\n'
        'opening_at = "edge"\npour_back = [0.02]\n\n'
    )
    text = toml_text.replace("[packagings.carton]\n", table + "[packagings.carton]\n")
    cat = load_catalogue(broken(text=text))
    assert cat.packagings["pouch"].container == Container(
        "box", wall=0.002, opening=0.3, opening_at="edge", pour_back=(0.02,)
    )
    unknown = text.replace(
        "[packagings.pouch.container]\n", "[packagings.pouch.container]\nx = 1\n"
    )
    with pytest.raises(DataFormatError, match=r"packagings.pouch.container\].*unknown field 'x'"):
        load_catalogue(broken(text=unknown))


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("opening = 0.55", "opening = 1.4", r"packagings.can.container\].*field 'opening'.*larger"),
        ("opening = 0.55", "opening = -0.1", r"field 'opening': must be at least 0"),
        ('body = "cylinder"\nopening = 0.55', 'body = "sphere"', r"unknown container body"),
        ("opening = 0.55", "opening = 0.55\nwall = 0", r"field 'wall': must be positive"),
        ("opening = 0.55", "opening = 0.55\ntippable = 1", r"field 'tippable': expected true"),
        ("opening = 0.55", "opening = 0\nscoopable = true", r"field 'scoopable': a closed"),
        ("opening = 0.55", "opening = 0.55\npour_back = []", r"field 'pour_back'"),
    ],
)
def test_bad_container_fields_name_entry_and_field(broken, old, new, message) -> None:
    with pytest.raises(DataFormatError, match=message):
        load_catalogue(broken("[packagings.can.container]", old, new))


def test_an_opening_larger_than_a_beverages_body_names_both(broken) -> None:
    path = broken("[packagings.bottle.container]", "opening_min = 0.036", "opening_min = 0.09")
    with pytest.raises(DataFormatError) as error:
        load_catalogue(path)
    text = str(error.value)
    assert "[beverages.tea_e]" in text and "field 'packaging'" in text
    assert (
        "larger than the body's inside" in text
        and "packagings.bottle.container.opening_min" in text
    )


def test_walls_thicker_than_a_body_are_the_beverages_size(broken) -> None:
    path = broken("[packagings.sachet.container]", "wall = 0.0015", "wall = 0.004")
    with pytest.raises(DataFormatError, match=r"\[beverages.coffee_b\].*field 'size'.*walls"):
        load_catalogue(path)


def test_a_bad_phase_and_a_carbonated_powder_are_errors(broken) -> None:
    with pytest.raises(DataFormatError, match=r"forms.powder\].*unknown phase 'gas'"):
        load_catalogue(broken("[forms.powder]", 'phase = "powder"', 'phase = "gas"'))
    with pytest.raises(DataFormatError, match=r"forms.powder\].*only a liquid can be carbonated"):
        load_catalogue(broken("[forms.powder]", "carbonated = false", "carbonated = true"))


def test_a_mass_of_zero_is_an_error_naming_the_beverage(broken) -> None:
    with pytest.raises(DataFormatError, match=r"\[beverages.coffee_a\].*field 'mass'"):
        load_catalogue(broken("[beverages.coffee_a]", "mass = 0.35", "mass = 0"))

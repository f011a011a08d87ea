from __future__ import annotations

from pathlib import Path

import pytest

from kg.errors import DataFormatError, DataNotFoundError
from kg.makedrink import load_catalogue
from kg.makedrink.fields import COLOURS

BEV = "[beverages.coffee_a]"


def test_packaged_counts(catalogue) -> None:
    summary = catalogue.summary()
    assert summary["beverages"] == 20
    assert summary["categories"] == 4
    assert summary["templates"] == 36
    assert summary["priors"] == 9
    assert summary["tests"] == 27
    assert {t: len(catalogue.priors(t)) for t in catalogue.task_types} == {
        "Pour_Drink": 3,
        "Stir_Drink": 3,
        "Make_Drink": 3,
    }
    assert all(len(catalogue.tests(t)) == 9 for t in catalogue.task_types)
    for category in ("coffee", "tea", "soda", "milk"):
        keys = [b.key for b in catalogue.beverages.values() if b.category == category]
        assert keys == [f"{category}_{letter}" for letter in "abcde"]


def test_beverage_assignment(catalogue) -> None:
    expected = {
        "coffee_a": ("granules", "jar"), "coffee_b": ("powder", "sachet"),
        "coffee_c": ("powder", "tea_bag"), "coffee_d": ("powder", "tin"),
        "coffee_e": ("liquid", "can"), "tea_a": ("leaves", "tea_bag"),
        "tea_b": ("leaves", "tea_bag"), "tea_c": ("leaves", "tin"), "tea_d": ("powder", "jar"),
        "tea_e": ("liquid", "bottle"), "soda_a": ("sparkling_liquid", "can"),
        "soda_b": ("sparkling_liquid", "bottle"), "soda_c": ("sparkling_liquid", "can"),
        "soda_d": ("powder", "sachet"), "soda_e": ("sparkling_liquid", "bottle"),
        "milk_a": ("liquid", "carton"), "milk_b": ("powder", "jar"),
        "milk_c": ("powder", "sachet"), "milk_d": ("powder", "tin"),
        "milk_e": ("sparkling_liquid", "can"),
    }  # fmt: skip
    got = {b.key: (b.form, b.packaging) for b in catalogue.beverages.values()}
    assert got == expected


def test_physical_properties_are_plausible(catalogue) -> None:
    stroke = catalogue.agents["robotiq_2f85.i"].properties["stroke"]
    payload = catalogue.agents["ur5.i"].properties["payload"]
    for bev in catalogue.beverages.values():
        assert len(bev.colour) == 4 and all(0 <= c <= 1 for c in bev.colour)
        assert bev.mass < payload
        if "graspable" in catalogue.affordances_of(bev.name):
            assert min(bev.size[:2]) <= stroke, bev.key  # fits between the fingers
    for form in catalogue.forms.values():
        assert 0 < form.particle_radius < 0.01
        assert form.particles_per_dose > 0
    reach = catalogue.agents["ur5.i"].properties["reach"]
    for name, area in catalogue.scene.items():
        if name.endswith("_area.l") or "area" in name:
            x, y = area.properties["position"]
            assert (x * x + y * y) ** 0.5 < reach


def test_colour_names_resolve(catalogue) -> None:
    assert catalogue.beverages["soda_a"].colour == COLOURS["red"]
    assert catalogue.objects["cup.o"].properties["colour"] == list(COLOURS["white"])


def test_template_lookup(catalogue) -> None:
    assert catalogue.template("Pour_Coffee_a.t") is catalogue.template("Pour_Coffee_a")
    with pytest.raises(KeyError, match="unknown template 'Pour_Nothing'"):
        catalogue.template("Pour_Nothing")
    assert catalogue.beverage("coffee_a.o").label == "instant coffee granules"


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(DataNotFoundError, match="does not exist"):
        load_catalogue(tmp_path / "nope.toml")


def _error(path: Path) -> DataFormatError:
    with pytest.raises(DataFormatError) as info:
        load_catalogue(path)
    assert str(path) in str(info.value)
    return info.value


def _line(path: Path, needle: str) -> int:
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if needle in line)


def test_unknown_packaging(broken) -> None:
    path = broken(BEV, 'packaging = "jar"', 'packaging = "crate"')
    error = _error(path)
    assert error.entry == "beverages.coffee_a"
    assert "field 'packaging': unknown packaging 'crate'; known: jar, tin, sachet" in str(error)
    assert error.line == _line(path, 'packaging = "crate"')


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('category = "coffee"', 'category = "juice"', "field 'category': unknown category 'juice'"),
        ('form = "granules"', 'form = "gel"', "field 'form': unknown form 'gel'"),
        ('material = "glass"', 'material = "wood"', "field 'material': unknown material 'wood'"),
        ("mass = 0.35", 'mass = "heavy"', "field 'mass': expected a number (kg), got str 'heavy'"),
        ("mass = 0.35", "mass = -1", "field 'mass': must be a positive number (kg)"),
        (
            "size = [0.075, 0.075, 0.11]",
            "size = [0.075, 0.11]",
            "field 'size': expected a list of 3",
        ),
        ('shape = "cylinder"', 'shape = "torus"', "field 'shape': unknown shape 'torus'"),
        (
            "colour = [0.36, 0.22, 0.12, 1.0]",
            "colour = [2, 0, 0, 1]",
            "field 'colour': expected RGBA",
        ),
        ("colour = [0.36, 0.22, 0.12, 1.0]", 'colour = "mauve"', "unknown colour 'mauve'"),
        ('form = "granules"\n', "", "missing field 'form'"),
        ('label = "instant coffee granules"', "label = 3", "field 'label': expected a string"),
        ('shape = "cylinder"', 'shape = "cylinder"\ncolor = "red"', "unknown field 'color'"),
        ('shape = "cylinder"', 'shape = "cylinder"\nproperties = { x = [1, "a"] }', "mixes types"),
    ],
)
def test_bad_beverage_fields(broken, old: str, new: str, message: str) -> None:
    error = _error(broken(BEV, old, new))
    assert error.entry == "beverages.coffee_a"
    assert message in str(error)


def test_toml_syntax_error_has_line(broken, toml_text: str) -> None:
    path = broken(BEV, "mass = 0.35", "mass = = 0.35")
    error = _error(path)
    assert "TOML syntax error" in str(error)
    assert error.line == _line(path, "mass = = 0.35")


def test_toml_duplicate_key(broken) -> None:
    error = _error(broken(BEV, "mass = 0.35", "mass = 0.35\nmass = 0.4"))
    assert "TOML syntax error" in str(error) and error.line is not None


def test_duplicate_entity_name(broken, toml_text: str) -> None:
    error = _error(broken(text=toml_text + '\n[objects.coffee_a]\nlabel = "x"\n'))
    assert "duplicate entity name 'coffee_a.o'" in str(error)
    assert "objects.coffee_a" in str(error) or "beverages.coffee_a" in str(error)


def test_unknown_section(broken, toml_text: str) -> None:
    error = _error(broken(text=toml_text + "\n[drinks.x]\nlabel = 'x'\n"))
    assert "unknown section" in str(error) and error.entry == "drinks"


def test_missing_section(broken, toml_text: str) -> None:
    start = toml_text.index(
        "# -------------------------------------------------------------------------------- skills"
    )
    end = toml_text.index(
        "# ---------------------------------------------------------------------------- task types"
    )
    error = _error(broken(text=toml_text[:start] + toml_text[end:]))
    assert "missing or empty section [skills]" in str(error)


def test_unknown_template_references(broken) -> None:
    header = "[templates.Pour_Coffee_e]"
    error = _error(broken(header, 'beverage = "coffee_e"', 'beverage = "coffee_z"'))
    assert error.entry == "templates.Pour_Coffee_e"
    assert "field 'beverage': unknown beverage 'coffee_z'" in str(error)
    error = _error(broken(header, 'task_type = "Pour_Drink"', 'task_type = "Pour_Juice"'))
    assert "field 'task_type': unknown task type 'Pour_Juice'" in str(error)
    error = _error(broken(header, 'role = "test"', 'role = "train"'))
    assert "field 'role': unknown role 'train'; known: prior, test" in str(error)


def test_template_name_with_double_underscore(broken) -> None:
    error = _error(broken(None, "[templates.Pour_Coffee_e]", "[templates.Pour__Coffee_e]"))
    assert "bad name 'Pour__Coffee_e'" in str(error)


def test_unknown_skill_in_rule(broken) -> None:
    error = _error(broken(None, 'skill = "Scoop_Into_Cup"', 'skill = "Scoop_Into_Mug"'))
    assert error.entry == "rules.Pour_Drink[1]"
    assert "field 'skill': unknown skill 'Scoop_Into_Mug'" in str(error)


def test_unknown_condition_value(broken) -> None:
    error = _error(broken(None, 'packaging = ["jar", "tin"]', 'packaging = ["jar", "crate"]'))
    assert error.entry == "rules.Pour_Drink[1]"
    assert "unknown packaging 'crate'" in str(error)


def test_unknown_area_in_skill(broken) -> None:
    header = "[skills.Pour_Water]"
    error = _error(broken(header, 'from = "{kettle_area}"', 'from = "material_area_9.l"'))
    assert error.entry == "skills.Pour_Water"
    assert "field 'steps[0].from': unknown entity 'material_area_9.l'" in str(error)
    error = _error(broken(header, 'from = "{kettle_area}"', 'from = "{kettle_place}"'))
    assert "unknown placeholder {kettle_place}" in str(error)


def test_bad_step(broken) -> None:
    header = "[skills.Pour_Water]"
    error = _error(broken(header, 'into = "{cup}"', 'onto = "{cup}"'))
    assert "pour takes exactly one complement among into; got onto" in str(error)
    error = _error(broken(header, 'action = "pick"', 'action = "grab"'))
    assert "field 'steps[0].action': unknown action 'grab'" in str(error)


def test_unknown_relation_and_affordance(broken) -> None:
    error = _error(
        broken("[objects.cup]", 'on = ["production_area.l"]', 'atop = ["production_area.l"]')
    )
    assert "unknown relation 'atop'" in str(error) and error.entry == "objects.cup"
    error = _error(broken("[packagings.jar]", '["scoopable"]', '["spoonable"]'))
    assert "field 'affords': unknown affordance 'spoonable'" in str(error)


def test_bad_predicate(broken) -> None:
    header = "[actions.pick]"
    error = _error(broken(header, '"hand_empty", ', '"hand_free", '))
    assert error.entry == "actions.pick"
    assert "field 'pre': unknown predicate 'hand_free'" in str(error)
    error = _error(broken(header, '"holding(?object)", ', '"affords(?object, graspable)", '))
    assert "field 'post': 'affords' cannot be changed by an action" in str(error)


def test_template_without_rule(broken) -> None:
    text = broken(
        None,
        'when = { packaging = ["tea_bag"] }\nskill = "Drop_Into_Cup"',
        'when = { packaging = ["tea_bag"], category = ["milk"] }\nskill = "Drop_Into_Cup"',
    )
    error = _error(text)
    assert error.entry == "templates.Pour_Tea_a"
    assert "no rule of task type 'Pour_Drink' covers beverage 'tea_a'" in str(error)


def test_rule_cycle(broken) -> None:
    path = broken(
        None,
        'when = { packaging = ["tea_bag"] }\nskill = "Drop_Into_Cup"',
        'when = { packaging = ["tea_bag"] }\nparts = [{ task = "Make_Drink" }]',
    )
    assert "cycle: Pour_Drink -> Make_Drink -> Pour_Drink" in str(_error(path))


def test_unexecutable_rule_is_reported(broken) -> None:
    # jars cannot be grasped and poured: the symbolic check catches the bad rule.
    path = broken(None, 'skill = "Scoop_Into_Cup"', 'skill = "Pour_From_Container"')
    error = _error(path)
    assert error.entry == "templates.Pour_Coffee_a"
    assert "(from rules.Pour_Drink[1]) cannot be executed" in str(error)
    assert "affords(?object, graspable) fails" in str(error)
    assert load_catalogue(path, check_execution=False).summary()["templates"] == 36


def test_goal_not_reached(broken) -> None:
    path = broken("[task_types.Pour_Drink]", 'goal = ["', 'goal = ["mixed({cup})", "')
    assert "does not reach the goal of Pour_Drink: mixed(cup.o) still false" in str(_error(path))


def test_explicit_steps_override(broken, toml_text: str) -> None:
    extra = """
[templates.Pour_Twice_a]
task_type = "Pour_Drink"
beverage = "soda_a"
role = "test"
steps = [
  { action = "pick", object = "{beverage}", from = "{beverage_area}" },
  { action = "pour", object = "{beverage}", into = "{cup}" },
  { action = "place", object = "{beverage}", on = "{beverage_area}" },
]
"""
    catalogue = load_catalogue(broken(text=toml_text + extra))
    assert catalogue.summary()["templates"] == 37
    from kg.makedrink import ground_truth

    assert [s.signature for s in ground_truth(catalogue, "Pour_Twice_a")] == [
        s.signature for s in ground_truth(catalogue, "Pour_Soda_a")
    ]
    bad = extra.replace('into = "{cup}"', 'into = "{kettle}"')
    error = _error(broken(text=toml_text + bad))
    assert error.entry == "templates.Pour_Twice_a"
    assert "affords(?complement, receptacle) fails" in str(error)


COLA = """
[beverages.bottled_cola]
label = "cola"
category = "soda"
form = "sparkling_liquid"
packaging = "bottle"
material = "plastic"
size = [0.06, 0.06, 0.2]
mass = 0.5
shape = "cylinder"
colour = "red"

[templates.Pour_Bottled_Cola]
task_type = "Pour_Drink"
beverage = "bottled_cola"
role = "test"
"""


def test_user_catalogue_with_other_counts(broken, toml_text: str) -> None:
    summary = load_catalogue(broken(text=toml_text + COLA)).summary()
    assert (summary["beverages"], summary["templates"], summary["tests"]) == (21, 37, 28)

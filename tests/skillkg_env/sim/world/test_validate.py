"""A new packaging runs in physics from its catalogue table; bad ones fail before simulating."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from kg.errors import DataFormatError
from kg.makedrink import default_path, load_catalogue
from kg.makedrink.model import Catalogue
from skillkg_env.execution import ExecutorContext
from skillkg_env.sim.world import NOMINAL, build_world
from skillkg_env.sim.world.validate import check_catalogue
from tests.skillkg_env.sim.helpers import step_seconds, unnamed_elements, warnings

POUCH = (
    '[packagings.pouch]\nlabel = "drink pouch"\ndescription = "A foil pouch."\n'
    'affords = ["graspable", "pourable"]\n\n'
    '[packagings.pouch.container]\nbody = "box"\nwall = 0.002\nopening = 0.35\n'
    'opening_at = "edge"\npour_back = [0.02, 0.01]\n\n'
)
NARROW_BOTTLE = (
    '[packagings.flask]\nlabel = "narrow-necked bottle"\ndescription = "A narrow neck."\n'
    'affords = ["graspable", "pourable"]\n\n'
    '[packagings.flask.container]\nbody = "cylinder"\nopening = 0.3\nopening_min = 0.02\n'
    "neck = 0.6\n\n"
)


def catalogue_with(tmp_path: Path, table: str, beverage: str, edits: dict[str, str]) -> Catalogue:
    """The packaged catalogue with ``table`` added and ``beverage``'s fields replaced."""
    text = default_path().read_text(encoding="utf-8")
    text = text.replace("[packagings.carton]\n", table + "[packagings.carton]\n")
    key = table.split("]", 1)[0].removeprefix("[packagings.")
    text = text.replace('"carton", "sachet"]', f'"carton", "sachet", "{key}"]')  # poured as these
    header = f"\n[beverages.{beverage}]\n"
    start = text.index(header) + len(header)
    end = text.index("\n[", start)
    lines = text[start:end].split("\n")
    for i, line in enumerate(lines):
        key = line.split("=", 1)[0].strip()
        if key in edits:
            lines[i] = f"{key} = {edits[key]}"
    text = text[:start] + "\n".join(lines) + text[end:]
    path = tmp_path / "make_drink.toml"
    path.write_text(text, encoding="utf-8")
    return load_catalogue(path)


@pytest.mark.parametrize(
    ("table", "beverage", "edits", "task"),
    [
        (POUCH, "milk_c", {"packaging": '"pouch"', "size": "[0.06, 0.02, 0.1]"}, "Pour_Milk_c"),
        (NARROW_BOTTLE, "tea_e", {"packaging": '"flask"'}, "Pour_Tea_e"),
    ],
    ids=["pouch", "narrow-necked bottle"],
)
def test_a_new_packaging_builds_from_its_table(tmp_path, table, beverage, edits, task) -> None:
    catalogue = catalogue_with(tmp_path, table, beverage, edits)
    check_catalogue(catalogue)
    world = build_world(catalogue, task, seed=0, randomization=NOMINAL)
    name = world.sim_name(f"{beverage}.o")
    assert world.objects[name].container == catalogue.packagings[edits["packaging"][1:-1]].container
    assert unnamed_elements(world.model) == []
    start = world.pose(name)[0].copy()
    step_seconds(world.model, world.data, 0.5)
    assert warnings(world.data) == {}
    assert np.linalg.norm(world.pose(name)[0] - start) < 0.01  # it stands where it was put
    ids = world.substance_ids(f"{beverage}.o")
    assert ids.size > 0  # its dose is inside it


@pytest.mark.slow
def test_a_pouch_is_poured_in_physics_with_no_code_change(tmp_path) -> None:
    from kg.makedrink.oracle import ground_truth
    from skillkg_env.sim.executor import PhysicsExecutor

    edits = {"packaging": '"pouch"', "size": "[0.06, 0.02, 0.1]"}
    catalogue = catalogue_with(tmp_path, POUCH, "milk_c", edits)
    executor = PhysicsExecutor(ExecutorContext(catalogue, None))
    try:
        template = catalogue.template("Pour_Milk_c")
        result = executor.execute(template.name, ground_truth(catalogue, template), seed=0)
    finally:
        executor.close()
    assert result.success, result.failure_reason


def test_a_packaging_without_a_model_names_entry_and_field(tmp_path) -> None:
    table = '[packagings.pouch]\nlabel = "drink pouch"\naffords = ["graspable", "pourable"]\n\n'
    catalogue = catalogue_with(tmp_path, table, "milk_c", {"packaging": '"pouch"'})
    with pytest.raises(DataFormatError, match=r"packagings.pouch.*field 'container'.*add a"):
        check_catalogue(catalogue)


def test_a_dose_that_does_not_fit_its_package_names_entry_and_field(tmp_path) -> None:
    text = default_path().read_text(encoding="utf-8")
    text = text.replace("particles_per_dose = 80", "particles_per_dose = 4000", 1)
    path = tmp_path / "make_drink.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(DataFormatError, match=r"beverages\.\w+.*field 'size'.*does not fit"):
        check_catalogue(load_catalogue(path))


def test_the_executor_checks_the_catalogue_before_simulating(tmp_path) -> None:
    from skillkg_env.sim.executor import PhysicsExecutor

    table = '[packagings.pouch]\nlabel = "drink pouch"\naffords = ["graspable", "pourable"]\n\n'
    catalogue = catalogue_with(tmp_path, table, "milk_c", {"packaging": '"pouch"'})
    with pytest.raises(DataFormatError, match="no container model"):
        PhysicsExecutor(ExecutorContext(catalogue, None))

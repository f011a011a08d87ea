"""A task's world from the catalogue: objects, particles, prepared drinks, randomisation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from kg.makedrink import load_catalogue
from skillkg_env.sim import goals
from skillkg_env.sim.world import NOMINAL, Randomization, build_world
from skillkg_env.sim.world.layout import particle_spec
from skillkg_env.sim.world.queries import inside
from skillkg_env.sim.world.scene import AREA_SIZE, area_position
from tests.skillkg_env.sim.helpers import step_seconds, unnamed_elements, warnings


@pytest.fixture(scope="module")
def catalogue():
    return load_catalogue()


def in_area(world, name: str, area: str) -> bool:
    pos = world.pose(name)[0]
    return bool(np.all(np.abs(pos[:2] - area_position(area)[:2]) <= np.asarray(AREA_SIZE) / 2))


def test_make_world_places_every_object_at_its_area(catalogue):
    world = build_world(catalogue, "Make_Coffee_a", seed=3)
    expected = {
        "cup": "production_area",
        "kettle": "material_area_2",
        "spoon": "stirring_area",
        "coffee_a": "material_area_1",
    }
    assert set(world.objects) == set(expected)
    for name, area in expected.items():
        assert world.objects[name].area == area
        assert in_area(world, name, area)
        assert goals.standing(world, name)
    assert world.sim_name("coffee_a.o") == "coffee_a"
    assert world.sim_name("production_area.l") == "production_area"
    assert unnamed_elements(world.model) == []
    assert warnings(world.data) == {}


def test_particles_keep_the_dose_volume_but_are_coarser(catalogue):
    water = particle_spec(catalogue, "water.o", (0, 0, 1, 1))
    assert (water.count, water.radius, water.phase) == (30, 0.006, "liquid")  # 100 x 4 mm
    liquid = particle_spec(catalogue, "coffee_e.o", (0, 0, 1, 1))
    assert (liquid.count, liquid.radius) == (24, 0.006)  # 80 x 4 mm
    powder = particle_spec(catalogue, "coffee_b.o", (0, 0, 1, 1))
    assert (powder.count, powder.radius, powder.phase) == (9, 0.005, "powder")  # 40 x 3 mm
    world = build_world(catalogue, "Pour_Coffee_e", seed=0)
    ids = world.substance_ids("coffee_e.o")
    assert ids.size == 24
    assert inside(world, ids, "coffee_e").all()
    assert world.doses["coffee_e.o"] == 24


def test_stock_container_is_full_and_scoopable(catalogue):
    world = build_world(catalogue, "Pour_Coffee_d", seed=0)
    ids = world.substance_ids("coffee_d.o")
    assert ids.size > 20
    assert inside(world, ids, "coffee_d").all()
    height = world.objects["coffee_d"].size[2]
    floor = world.stock_floor["coffee_d"]
    assert 0.0 < floor < height - 0.015  # a plug with loose layers above it
    top = world.data.xpos[ids][:, 2].max() - world.pose("coffee_d")[0][2]
    assert height - 0.015 < top < height  # the loose particles reach near the rim
    assert world.doses["coffee_d.o"] >= 2  # a spoonful


def test_stir_task_starts_with_the_drink_in_the_cup(catalogue):
    world = build_world(catalogue, "Stir_Milk_d", seed=1)
    start = goals.start_counts(world)
    assert start["water.o"] == world.doses["water.o"]
    assert start["milk_d.o"] >= 2
    assert inside(world, world.substance_ids("water.o"), "cup").all()
    kettle_water = [g for (s, o), g in world.groups.items() if o == "kettle"]
    assert kettle_water == []  # the water was poured


def test_tea_bag_is_dropped_into_the_cup_with_its_tag_above_the_rim(catalogue):
    world = build_world(catalogue, "Stir_Tea_a", seed=2)
    assert world.objects["tea_a"].host == "cup"
    assert goals.in_cup(world, "tea_a", "cup")
    tag = world.data.geom_xpos[world.model.geom("tea_a/tag").id]
    assert tag[2] > world.site("cup/mouth")[2]
    assert world.data.time == 0.0


def test_same_seed_same_world_and_ranges_respected(catalogue):
    a = build_world(catalogue, "Pour_Soda_a", seed=11)
    b = build_world(catalogue, "Pour_Soda_a", seed=11)
    c = build_world(catalogue, "Pour_Soda_a", seed=12)
    np.testing.assert_array_equal(a.data.qpos, b.data.qpos)
    np.testing.assert_array_equal(a.model.body_mass, b.model.body_mass)
    assert not np.array_equal(a.data.qpos, c.data.qpos)
    ranges = Randomization()
    for world in (a, c):
        for name, obj in world.objects.items():
            offset = world.pose(name)[0][:2] - area_position(obj.area)[:2]
            assert np.all(np.abs(offset) <= ranges.position + 1e-6)
            error = world.perception_error[name]
            assert np.linalg.norm(error) < 5 * ranges.perception
    nominal = build_world(catalogue, "Pour_Soda_a", seed=11, randomization=NOMINAL)
    for name, obj in nominal.objects.items():
        np.testing.assert_allclose(
            nominal.pose(name)[0][:2], area_position(obj.area)[:2], atol=1e-9
        )
        assert np.all(nominal.perception_error[name] == 0.0)
    spoon_yaw = math.atan2(*nominal.pose("spoon")[1][1::-1, 0])
    assert abs(abs(spoon_yaw) - math.pi) < 1e-6  # the handle points back at the robot


def test_unknown_entity_is_a_clear_error(catalogue):
    world = build_world(catalogue, "Pour_Tea_a", seed=0, randomization=NOMINAL)
    with pytest.raises(KeyError, match="not in the world of Pour_Tea_a"):
        world.sim_name("coffee_e.o")


def test_every_templates_world_compiles_steps_one_second_quietly_and_is_named(catalogue):
    for template in catalogue.templates:
        world = build_world(catalogue, template, seed=0)
        assert unnamed_elements(world.model) == [], template
        start = {name: world.pose(name)[0].copy() for name in world.objects}
        step_seconds(world.model, world.data, 1.0)
        assert warnings(world.data) == {}, template
        for name, pos in start.items():  # nothing moved off by itself at rest
            assert np.linalg.norm(world.pose(name)[0] - pos) < 0.01, (template, name)

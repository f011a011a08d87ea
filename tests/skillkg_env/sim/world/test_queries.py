"""Questions about a world's state: particles in containers, spilled, held, standing."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from kg.makedrink import load_catalogue
from skillkg_env.sim.goals import UPRIGHT_TILT, standing
from skillkg_env.sim.primitives.carry import PLACED_TILT
from skillkg_env.sim.world import NOMINAL, build_world
from skillkg_env.sim.world.queries import contents, held, inside, point_inside, spilled, upright
from skillkg_env.sim.world.welds import engage_grasp_weld, release_grasp_weld


@pytest.fixture()
def world():
    return build_world(load_catalogue(), "Pour_Coffee_e", seed=0, randomization=NOMINAL)


def test_a_full_can_holds_its_dose(world):
    ids = world.substance_ids("coffee_e.o")
    assert np.array_equal(np.sort(contents(world, "coffee_e")), np.sort(ids))
    assert inside(world, ids, "coffee_e").all() and not inside(world, ids, "cup").any()
    assert contents(world, "cup").size == 0


def test_spilled_particles_are_counted(world):
    ids = world.substance_ids("coffee_e.o")
    assert spilled(world, ids).sum() == 0
    model, data = world.model, world.data
    for body in ids[:5]:  # five particles onto the table, far from every container
        adr = model.jnt_qposadr[model.body_jntadr[body]]
        data.qpos[adr : adr + 3] = [0.2, -0.05 + 0.02 * (body - ids[0]), 0.76]
    mujoco.mj_forward(model, data)
    assert spilled(world, ids).sum() == 5


def test_held_reads_the_grasp_welds(world):
    assert held(world) == []
    engage_grasp_weld(world.model, world.data, "cup")
    assert held(world) == ["cup"]
    release_grasp_weld(world.model, world.data, "cup")
    assert held(world) == []


def test_the_placed_and_the_standing_tilts_differ(world):
    """A cup tilted 22 deg still stands for the goal but was not placed upright by the robot."""
    assert PLACED_TILT < math.radians(22) < UPRIGHT_TILT
    model, data = world.model, world.data
    adr = model.jnt_qposadr[model.body_jntadr[world.body("cup")]]
    half = math.radians(22) / 2
    data.qpos[adr + 3 : adr + 7] = [math.cos(half), math.sin(half), 0.0, 0.0]
    mujoco.mj_forward(model, data)
    assert standing(world, "cup") and upright(world, "cup", UPRIGHT_TILT)
    assert not upright(world, "cup", PLACED_TILT)


def test_a_point_inside_a_container(world):
    mouth = world.site("cup/mouth")
    assert point_inside(world, mouth - np.array([0.0, 0.0, 0.03]), "cup", slack=0.0)
    assert not point_inside(world, mouth + np.array([0.0, 0.0, 0.03]), "cup", slack=0.01)

"""Each action primitive runs in physics at the nominal poses and does what it says."""

from __future__ import annotations

import numpy as np
import pytest

from kg.makedrink import load_catalogue
from kg.store.base import ActionStep
from skillkg_env.sim import goals
from skillkg_env.sim.motion.errors import PrimitiveError
from skillkg_env.sim.motion.robot import Robot
from skillkg_env.sim.primitives.carry import pick, place_in, place_on
from skillkg_env.sim.primitives.dispatch import run_step
from skillkg_env.sim.primitives.mix import dip, stir, swirl
from skillkg_env.sim.primitives.pour import pour
from skillkg_env.sim.primitives.scoop import bowl_contents, scoop
from skillkg_env.sim.world import NOMINAL, build_world
from skillkg_env.sim.world.queries import inside, spilled
from skillkg_env.sim.world.welds import pin_weld_ids
from tests.skillkg_env.sim.helpers import warnings


@pytest.fixture(scope="module")
def catalogue():
    return load_catalogue()


def setup(catalogue, task: str):
    world = build_world(catalogue, task, seed=0, randomization=NOMINAL)
    trace = goals.Trace(world)
    return world, Robot(world, [trace]), trace


def in_cup(world, substance: str) -> int:
    return int(inside(world, world.substance_ids(substance), "cup").sum())


def test_pick_lifts_and_place_puts_back_upright(catalogue):
    world, robot, _ = setup(catalogue, "Pour_Coffee_e")
    start = world.pose("coffee_e")[0].copy()
    pick(robot, "coffee_e")
    assert robot.holding() == "coffee_e"
    assert world.pose("coffee_e")[0][2] > start[2] + 0.1
    place_on(robot, "coffee_e", "material_area_1", start[:2])
    assert robot.holding() is None
    end = world.pose("coffee_e")[0]
    assert np.linalg.norm(end[:2] - start[:2]) < 0.01
    assert goals.standing(world, "coffee_e")
    assert inside(world, world.substance_ids("coffee_e.o"), "coffee_e").all()
    assert warnings(world.data) == {}


def test_pour_a_can_into_the_cup(catalogue):
    world, robot, _ = setup(catalogue, "Pour_Coffee_e")
    pick(robot, "coffee_e")
    pour(robot, "coffee_e", "cup")
    robot.wait(0.5)
    ids = world.substance_ids("coffee_e.o")
    assert in_cup(world, "coffee_e.o") >= goals.POUR_FRACTION * ids.size
    assert spilled(world, ids).sum() <= goals.SPILL_FRACTION * ids.size
    assert goals.standing(world, "cup")


def test_scoop_then_pour_the_spoon(catalogue):
    world, robot, _ = setup(catalogue, "Pour_Coffee_d")
    pick(robot, "spoon")
    scoop(robot, "coffee_d", "spoon")
    pinned = sum(
        int(world.data.eq_active[w])
        for w in range(world.model.neq)
        if "_pin_" in world.model.equality(w).name
    )
    assert pinned >= 1
    pins = pin_weld_ids(world.model, "spoon")
    engaged = np.array([b for b, w in pins.items() if world.data.eq_active[w]])
    assert bowl_contents(world, "spoon", engaged).all()  # pinned inside the bowl, none above
    pour(robot, "spoon", "cup")
    robot.wait(0.5)
    assert goals.POUR_FRACTION * pinned <= in_cup(world, "coffee_d.o") <= goals.OVERDOSE * pinned
    assert spilled(world, world.substance_ids("coffee_d.o")).sum() <= 1


def test_drop_a_tea_bag_into_the_cup(catalogue):
    world, robot, _ = setup(catalogue, "Pour_Tea_a")
    pick(robot, "tea_a")
    place_in(robot, "tea_a", "cup")
    assert robot.holding() is None
    assert goals.in_cup(world, "tea_a", "cup")


def test_stir_circles_the_spoon_inside_the_cup(catalogue):
    world, robot, trace = setup(catalogue, "Stir_Milk_a")
    before = in_cup(world, "milk_a.o")
    pick(robot, "spoon")
    stir(robot, "spoon", "cup")
    assert trace.stir_turns >= 2
    assert trace.agitation_s >= goals.MIN_AGITATION  # the content was set moving
    assert in_cup(world, "milk_a.o") >= goals.KEEP_FRACTION * before


def test_dip_moves_the_bag_up_and_down_in_the_water(catalogue):
    world, robot, trace = setup(catalogue, "Stir_Tea_a")
    pick(robot, "tea_a")
    dip(robot, "tea_a", "cup")
    assert trace.steep_s >= goals.STEEP_TIME
    place_on(robot, "tea_a", "stirring_area")
    assert not goals.in_cup(world, "tea_a", "cup")


def test_swirl_moves_the_held_cup_in_circles(catalogue):
    world, robot, trace = setup(catalogue, "Stir_Soda_c")
    before = in_cup(world, "soda_c.o")
    pick(robot, "cup")
    swirl(robot, "cup", "production_area")
    place_on(robot, "cup", "production_area")
    assert trace.swirl_turns >= 2
    assert in_cup(world, "soda_c.o") >= goals.KEEP_FRACTION * before
    assert goals.standing(world, "cup")


def test_physical_preconditions_are_read_from_the_state(catalogue):
    _, robot, _ = setup(catalogue, "Pour_Tea_a")
    with pytest.raises(PrimitiveError, match="not_holding"):
        pour(robot, "tea_a", "cup")
    pick(robot, "tea_a")
    with pytest.raises(PrimitiveError, match="grasp_failed: the gripper already holds tea_a"):
        pick(robot, "cup")
    with pytest.raises(PrimitiveError, match="not_holding"):
        place_on(robot, "cup", "production_area")


def test_run_step_reports_reasons_instead_of_raising(catalogue):
    _, robot, _ = setup(catalogue, "Pour_Tea_a")
    unknown = ActionStep("fly_X.a", "fly.a", "ur5.i", "tea_a.o", (("to", "cup.o"),))
    outcome = run_step(robot, unknown)
    assert not outcome.success and outcome.reason == "unknown_action: fly.a"
    stranger = ActionStep("pick_X.a", "pick.a", "ur5.i", "coffee_e.o", (("from", "cup.o"),))
    outcome = run_step(robot, stranger)
    assert not outcome.success and outcome.reason.startswith("invalid_step:")
    pour_step = ActionStep("pour_X.a", "pour.a", "ur5.i", "tea_a.o", (("into", "cup.o"),))
    outcome = run_step(robot, pour_step)
    assert not outcome.success and outcome.reason.startswith("not_holding")

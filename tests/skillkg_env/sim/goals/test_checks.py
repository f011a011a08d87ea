"""Goal checks read the simulation: wrong sequences fail because of what happened physically."""

from __future__ import annotations

import math

import mujoco
import pytest

from kg.makedrink import build_make_drink_kb, load_catalogue
from kg.transfer import transfer
from skillkg_env.execution import ExecutorContext
from skillkg_env.sim import goals
from skillkg_env.sim.executor import PhysicsExecutor
from skillkg_env.sim.world import NOMINAL, build_world


@pytest.fixture(scope="module")
def catalogue():
    return load_catalogue()


@pytest.fixture(scope="module")
def kb(catalogue):
    return build_make_drink_kb(catalogue)


def transferred(kb, prior: str, task: str):
    return transfer(kb, f"{prior}.t", f"{task}.t")


def check(world) -> goals.GoalResult:
    return goals.check_goal(world, goals.Trace(world), goals.start_counts(world))


def test_nothing_done_is_no_drink(catalogue):
    pour = check(build_world(catalogue, "Pour_Coffee_e", seed=0, randomization=NOMINAL))
    assert not pour.satisfied
    assert pour.unmet == ("coffee_e.o in cup: 0 < 12 particles",)
    stir = check(build_world(catalogue, "Stir_Milk_a", seed=0, randomization=NOMINAL))
    assert not stir.satisfied
    assert stir.unmet[0].startswith("not mixed: ")
    make = check(build_world(catalogue, "Make_Tea_a", seed=0, randomization=NOMINAL))
    assert any("water.o in cup: 0" in u for u in make.unmet)
    assert any(u.startswith("tea_a.o not steeped") for u in make.unmet)


def test_a_prepared_tea_bag_counts_as_poured(catalogue):
    world = build_world(catalogue, "Stir_Tea_a", seed=0, randomization=NOMINAL)
    assert goals.in_cup(world, "tea_a", "cup")
    result = check(world)
    assert "tea_a.o left in the cup" in result.unmet


def test_a_knocked_over_cup_fails_every_goal(catalogue):
    world = build_world(catalogue, "Pour_Tea_a", seed=0, randomization=NOMINAL)
    model, data = world.model, world.data
    joint = model.body_jntadr[world.body("cup")]
    adr = model.jnt_qposadr[joint]
    data.qpos[adr + 3 : adr + 7] = [math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0]
    mujoco.mj_forward(model, data)
    assert not goals.standing(world, "cup")
    assert "cup knocked over" in check(world).unmet


def run(catalogue, task: str, steps, seed: int = 0):
    executor = PhysicsExecutor(ExecutorContext(catalogue, None), randomization=NOMINAL)
    try:
        result = executor.execute(f"{task}.t", steps, seed=seed)
        return result, executor.last_goal
    finally:
        executor.close()


def test_canned_soda_sequence_on_a_tea_bag_leaves_no_bag_in_the_cup(catalogue, kb):
    steps = transferred(kb, "Pour_Soda_a", "Pour_Tea_a")
    assert [s.concept for s in steps] == ["pick.a", "pour.a", "place.a"]
    result, goal = run(catalogue, "Pour_Tea_a", steps)
    assert not result.success
    assert "tea_a.o is not in the cup" in goal.unmet


def test_a_jar_poured_like_a_can_is_not_a_spoonful(catalogue, kb):
    steps = transferred(kb, "Pour_Soda_a", "Pour_Coffee_a")
    result, goal = run(catalogue, "Pour_Coffee_a", steps)
    assert not result.success
    assert goal.measures["lifted"] == {}  # no spoonful was scooped out of the jar
    assert any(u.startswith("no spoonful of coffee_a.o was lifted") for u in goal.unmet)


def test_stirring_a_carbonated_drink_with_a_spoon_foams_it_over(catalogue, kb):
    steps = transferred(kb, "Stir_Milk_a", "Stir_Soda_c")
    assert [s.concept for s in steps] == ["pick.a", "stir.a", "place.a"]
    result, goal = run(catalogue, "Stir_Soda_c", steps)
    assert all(step.success for step in result.steps)  # every motion ran
    assert not result.success
    assert any(u.startswith("foamed over") for u in goal.unmet)
    assert goal.measures["stir_turns"] >= 2  # it was stirred, and foamed
    assert goal.satisfied_measured  # the declared rule alone decided it
    assert [c.name for c in goal.checks if not c.passed] == ["no_foam"]


def test_a_sachet_dropped_into_the_cup_is_not_poured(catalogue, kb):
    steps = transferred(kb, "Pour_Tea_a", "Pour_Milk_c")  # a tea bag's sequence on a sachet
    result, goal = run(catalogue, "Pour_Milk_c", steps)
    assert all(step.success for step in result.steps)  # the sachet really went into the cup
    counts = goal.measures["particles"]["milk_c.o"]
    assert counts["in_cup"] > 0  # its powder is in the cup only inside its sachet
    assert not result.success
    assert "milk_c is inside the cup" in goal.unmet


def test_swirling_a_powder_is_judged_by_the_same_measure(catalogue, kb):
    steps = transferred(kb, "Stir_Soda_c", "Stir_Milk_d")  # a soda's swirl on cocoa powder
    result, goal = run(catalogue, "Stir_Milk_d", steps)
    assert all(step.success for step in result.steps)
    assert goal.measures["swirl_turns"] >= 2  # it was swirled
    mixed = {c.name: c for c in goal.checks}["mixed"]
    assert mixed.kind == goals.MEASURED  # no rule on the powder's form decides it
    assert mixed.passed == (goal.measures["agitation_s"] >= goals.MIN_AGITATION)
    assert result.success == goal.satisfied

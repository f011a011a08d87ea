"""The action primitives of the make-drink templates, executed in physics.

:func:`run_step` runs one :class:`~kg.store.base.ActionStep` (``pick``, ``place``, ``pour``,
``scoop``, ``stir``, ``dip``, ``swirl``) on a :class:`~skillkg_env.sim.primitives_motion.Robot`
and returns a :class:`PrimitiveOutcome`. Every primitive goes IK -> planning -> tracking with
the arm's actuators (nothing is teleported); the modules:

* :mod:`~skillkg_env.sim.primitives_motion`: the robot's motions, the grasp abstraction and
  the failure reasons (:data:`~skillkg_env.sim.primitives_motion.REASONS`).
* :mod:`~skillkg_env.sim.primitives_geometry`: grasps and pose arithmetic.
* :mod:`~skillkg_env.sim.primitives_carry`: pick, place on an area, place into the cup.
* :mod:`~skillkg_env.sim.primitives_pour`: pour a container, the kettle or the spoon.
* :mod:`~skillkg_env.sim.primitives_scoop`: scoop with the spoon (the pin abstraction).
* :mod:`~skillkg_env.sim.primitives_mix`: stir, dip, swirl.

A primitive checks only what the robot can physically tell (is the object in the gripper,
do the pads touch it, did the object land where it was put, did the pour spill); whether the
task got done is for :mod:`skillkg_env.sim.goals`.

Abstractions, each triggered by the geometric state and documented where it lives: the grasp
weld (both pads touch the object), the scoop's pins (particles lying in the bowl once it is
out of the stock), the stiff tea-bag string and the full stock containers
(:mod:`skillkg_env.sim.world`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kg.store.base import ActionStep
from skillkg_env.sim import goals
from skillkg_env.sim.primitives_carry import pick, place_in, place_on
from skillkg_env.sim.primitives_mix import dip, stir, swirl
from skillkg_env.sim.primitives_motion import REASONS, PrimitiveError, Robot
from skillkg_env.sim.primitives_pour import pour
from skillkg_env.sim.primitives_scoop import scoop
from skillkg_env.sim.scene import AREAS

PRIMITIVES = ("pick", "place", "pour", "scoop", "stir", "dip", "swirl")
POUR_SPILL_FRACTION = 0.5  # a pour whose particles mostly missed every container spilled


@dataclass(frozen=True)
class PrimitiveOutcome:
    """What one primitive did.

    Attributes:
        success: Whether it was carried out.
        reason: ``"<kind>: <detail>"`` with a kind of
            :data:`~skillkg_env.sim.primitives_motion.REASONS` (or ``unknown_action``,
            ``invalid_step``), ``None`` on success.
        sim_time_s: Simulated time it took, s.
    """

    success: bool
    reason: str | None
    sim_time_s: float


def _stem(concept: str) -> str:
    return concept[:-2] if concept.endswith(".a") else concept


def _names(robot: Robot, step: ActionStep) -> tuple[str, str, str]:
    """Simulation names of the step's object and complement, and the complement relation."""
    world = robot.world
    if step.object is None or len(step.complements) != 1:
        raise ValueError(f"{step.describe()} needs an object and exactly one complement")
    relation, target = step.complements[0]
    try:
        return world.sim_name(step.object), world.sim_name(target), relation
    except KeyError as error:
        raise ValueError(str(error.args[0])) from None


def _pour_and_check(robot: Robot, name: str, cup: str) -> None:
    world = robot.world
    ids = _contents(robot, name)
    before = goals.spilled(world, ids).sum() if ids.size else 0
    pour(robot, name, cup)
    robot.wait(0.3, "letting the pour settle")
    if ids.size:
        left = goals.inside(world, ids, name).sum()
        out = goals.spilled(world, ids).sum() - before
        poured = ids.size - left - before
        if poured > 0 and out > POUR_SPILL_FRACTION * poured:
            raise PrimitiveError("spilled", f"{out} of {poured} poured particles missed {cup}")


def _contents(robot: Robot, name: str) -> np.ndarray:
    """Particles inside object ``name`` now."""
    world = robot.world
    ids = [ids for ids in world.particle_ids.values() if ids.size]
    if not ids or world.objects[name].kind == "tea_bag":
        return np.zeros(0, dtype=int)
    every = np.concatenate(ids)
    return every[goals.inside(world, every, name)]


def _dispatch(robot: Robot, stem: str, step: ActionStep) -> None:
    obj, target, relation = _names(robot, step)
    if stem == "pick":
        pick(robot, obj)
    elif stem == "place":
        if target in AREAS:
            place_on(robot, obj, target, robot.memory.get(obj))
        else:
            place_in(robot, obj, target)
    elif stem == "pour":
        _pour_and_check(robot, obj, target)
    elif stem == "scoop":
        scoop(robot, obj, target)
    elif stem == "stir":
        stir(robot, obj, target)
    elif stem == "dip":
        dip(robot, obj, target)
    elif stem == "swirl":
        swirl(robot, obj, target if target in AREAS else "production_area")
    del relation


def run_step(robot: Robot, step: ActionStep) -> PrimitiveOutcome:
    """Execute one step in physics.

    Never raises for physical failures: they come back as an unsuccessful outcome (the
    simulation state is left as the failure left it).
    """
    start = robot.data.time
    stem = _stem(step.concept)
    if stem not in PRIMITIVES:
        return PrimitiveOutcome(False, f"unknown_action: {step.concept}", 0.0)
    try:
        if stem == "pick":  # where it came from, to put it back there
            obj = robot.world.sim_name(step.object) if step.object else None
            if obj in robot.world.objects:
                robot.memory[obj] = robot.world.perceived_position(obj)[:2]
        _dispatch(robot, stem, step)
    except PrimitiveError as failure:
        return PrimitiveOutcome(False, str(failure), robot.data.time - start)
    except (ValueError, KeyError) as error:
        return PrimitiveOutcome(False, f"invalid_step: {error}", robot.data.time - start)
    if not np.all(np.isfinite(robot.data.qpos)):
        return PrimitiveOutcome(False, "unstable: non-finite state", robot.data.time - start)
    return PrimitiveOutcome(True, None, robot.data.time - start)


__all__ = ["PRIMITIVES", "REASONS", "PrimitiveOutcome", "Robot", "run_step"]

"""The step dispatcher: one action step of a template, run as its primitive in physics.

:func:`run_step` runs one :class:`~kg.store.base.ActionStep` (``pick``, ``place``, ``pour``,
``scoop``, ``stir``, ``dip``, ``swirl``) on a :class:`~skillkg_env.sim.motion.robot.Robot`
and returns a :class:`PrimitiveOutcome`; physical failures come back as an outcome, never as
an exception. The primitives themselves are the sibling modules (see
:mod:`skillkg_env.sim.primitives`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kg.store.base import ActionStep
from skillkg_env.sim.motion.errors import PrimitiveError
from skillkg_env.sim.motion.robot import Robot
from skillkg_env.sim.primitives.carry import pick, place_in, place_on
from skillkg_env.sim.primitives.mix import dip, stir, swirl
from skillkg_env.sim.primitives.pour import pour_and_check
from skillkg_env.sim.primitives.scoop import scoop
from skillkg_env.sim.world.scene import AREAS

PRIMITIVES = ("pick", "place", "pour", "scoop", "stir", "dip", "swirl")


@dataclass(frozen=True)
class PrimitiveOutcome:
    """What one primitive did.

    Attributes:
        success: Whether it was carried out.
        reason: ``"<kind>: <detail>"`` with a kind of
            :data:`~skillkg_env.sim.motion.errors.REASONS` (or ``unknown_action``,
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
        pour_and_check(robot, obj, target)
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

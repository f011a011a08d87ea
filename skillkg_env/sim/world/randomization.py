"""Per-trial randomisation of a world: where objects stand, their dynamics, the robot's view.

Everything comes from one generator seeded by the trial seed, drawn in a fixed order by
:func:`~skillkg_env.sim.world.build.build_world`: the placements (:func:`draw_placements`),
the masses and frictions (:func:`randomize_dynamics`), then the perception errors
(:func:`draw_perception`); the same seed gives the same world.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from skillkg_env.sim.world.scene import Placement, object_body_id


@dataclass(frozen=True)
class Randomization:
    """Per-trial randomisation ranges (uniform unless said otherwise).

    Attributes:
        position: Half range of each object's x and y offset from its area centre, m.
        yaw: Half range of each object's yaw about its nominal yaw, rad.
        mass: Relative half range of each object's mass.
        friction: Relative half range of each object's sliding friction.
        perception: Standard deviation of the (fixed, per object) error on every position
            the robot reads, per horizontal axis, m.
    """

    position: float = 0.02
    yaw: float = 0.25
    mass: float = 0.1
    friction: float = 0.1
    perception: float = 0.002


#: No randomisation: every object at its area centre and nominal yaw.
NOMINAL = Randomization(0.0, 0.0, 0.0, 0.0, 0.0)


def draw_placements(
    ranges: Randomization, yaws: Mapping[str, float], rng: np.random.Generator
) -> dict[str, Placement]:
    """Each object's offset from its area's centre and its yaw about its nominal ``yaws``."""
    return {
        name: (
            tuple(rng.uniform(-ranges.position, ranges.position, 2)),
            nominal + rng.uniform(-ranges.yaw, ranges.yaw),
        )
        for name, nominal in yaws.items()
    }


def randomize_dynamics(
    model: mujoco.MjModel, names: Iterable[str], ranges: Randomization, rng: np.random.Generator
) -> None:
    """Scale each object's mass (and inertia) and sliding friction, in place."""
    for name in names:
        body = object_body_id(model, name)
        scale = 1.0 + rng.uniform(-ranges.mass, ranges.mass)
        model.body_mass[body] *= scale
        model.body_inertia[body] *= scale
        grip = 1.0 + rng.uniform(-ranges.friction, ranges.friction)
        geoms = np.flatnonzero(model.geom_bodyid == body)
        model.geom_friction[geoms, 0] *= grip


def draw_perception(
    ranges: Randomization, names: Iterable[str], rng: np.random.Generator
) -> dict[str, np.ndarray]:
    """The fixed error (x, y, 0), m, added to each object's position when the robot reads it."""
    return {
        name: np.array([*rng.normal(0.0, ranges.perception, 2), 0.0])
        if ranges.perception
        else np.zeros(3)
        for name in names
    }

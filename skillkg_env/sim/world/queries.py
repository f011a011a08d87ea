"""Questions about a world's current state, asked by the primitives and by the goal checks.

Pure reads of the MuJoCo state (no stepping): which particles lie in which container, which
lie in none, what the gripper holds, whether an object stands upright, whether a point lies in
a container. Thresholds that decide something (how upright is upright, how much slack) belong
to the caller: the robot judging its own placement and the goal judging the task ask the same
question with their own tolerances.
"""

from __future__ import annotations

import math

import numpy as np

from skillkg_env.sim.world.build import World
from skillkg_env.sim.world.cavities import Cavity, cavity, in_cavity
from skillkg_env.sim.world.welds import welded

HEAP_HEIGHT = 0.03  # m, above a container's cavity a particle still counts as in it (spilled)
INSIDE_SLACK = 0.002  # m, tolerance of "a particle inside a container"
HEAP_SLACK = 0.005  # m, tolerance of "a particle heaped in a container's opening"


def cavity_of(world: World, name: str) -> Cavity | None:
    """Object ``name``'s cavity (object frame), ``None`` for a solid object (a tea bag)."""
    obj = world.objects[name]
    return cavity(obj.kind, obj.size, obj.container)


def inside(
    world: World, ids: np.ndarray, container: str, slack: float = INSIDE_SLACK
) -> np.ndarray:
    """Mask of the particles ``ids`` inside ``container``'s cavity now."""
    space = cavity_of(world, container)
    if ids.size == 0 or space is None:
        return np.zeros(ids.size, dtype=bool)
    pos, rot = world.pose(container)
    return in_cavity(world.data.xpos[ids], pos, rot, space, slack)


def all_particles(world: World) -> np.ndarray:
    """Body ids of every particle of the world (every group, in group order)."""
    groups = [ids for ids in world.particle_ids.values() if ids.size]
    return np.concatenate(groups) if groups else np.zeros(0, dtype=int)


def contents(world: World, container: str) -> np.ndarray:
    """Body ids of the particles inside ``container`` now (none in a tea bag)."""
    every = all_particles(world)
    if every.size == 0 or cavity_of(world, container) is None:
        return np.zeros(0, dtype=int)
    return every[inside(world, every, container)]


def spilled(world: World, ids: np.ndarray) -> np.ndarray:
    """Mask of the particles ``ids`` that are in no container (on the table, the floor, ...).

    A particle heaped in a container's opening (up to :data:`HEAP_HEIGHT` above its cavity)
    still counts as in it.
    """
    out = np.ones(ids.size, dtype=bool)
    if ids.size == 0:
        return out
    points = world.data.xpos[ids]
    for name in world.objects:
        space = cavity_of(world, name)
        if space is None:
            continue
        heaped = space.heaped(HEAP_HEIGHT)
        pos, rot = world.pose(name)
        out &= ~in_cavity(points, pos, rot, heaped, slack=HEAP_SLACK)
    return out


def held(world: World) -> list[str]:
    """Objects welded to the gripper now (in the world's object order)."""
    return welded(world.model, world.data, world.objects)


def upright(world: World, name: str, max_tilt: float) -> bool:
    """Whether object ``name``'s z axis is within ``max_tilt`` rad of vertical."""
    return world.pose(name)[1][2, 2] >= math.cos(max_tilt)


def point_inside(world: World, point: np.ndarray, container: str, slack: float) -> bool:
    """Whether a world ``point`` lies in ``container``'s cavity (within ``slack`` m)."""
    space = cavity_of(world, container)
    if space is None:
        return False
    pos, rot = world.pose(container)
    return bool(in_cavity(point[None], pos, rot, space, slack)[0])

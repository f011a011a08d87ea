"""Scooping in physics: take a spoonful out of a stock container with the held spoon.

The spoon comes over the container with its bowl tipped :data:`SCOOP_PITCH` tip-down (so its
handle clears the rim while the bowl is below it) and its bowl :data:`BOWL_FORWARD` beyond the
container's axis, plunges :data:`PLUNGE_DEPTH` below the rim into the loose top of the stock,
comes up, and levels out. What the bowl brings up is up to the particles.

The scoop abstraction (the pin welds of :mod:`skillkg_env.sim.world.welds`): once the bowl is
out of the container, every stock particle lying inside the bowl's cavity is *pinned* to the
spoon with its pre-declared inactive weld (``<spoon>_pin_<particle>``), at its current relative
pose, so a spoonful does not roll off while the arm carries it (the real powder's cohesion).
The pins are triggered by the geometric state alone and released when the spoon is tipped over
the cup (:func:`~skillkg_env.sim.world.welds.release_pins`), after which the particles fall by
physics.
"""

from __future__ import annotations

import math

import numpy as np

from skillkg_env.sim.motion.errors import PrimitiveError
from skillkg_env.sim.motion.robot import Allowed, Robot
from skillkg_env.sim.primitives.candidates import first_feasible
from skillkg_env.sim.primitives.geometry import (
    SPOON_HEADINGS,
    held_offset,
    spoon_rotation,
    tcp_for,
)
from skillkg_env.sim.world.build import World
from skillkg_env.sim.world.cavities import in_cavity
from skillkg_env.sim.world.objects import WALL, spoon_bowl
from skillkg_env.sim.world.queries import cavity_of
from skillkg_env.sim.world.welds import engage_weld, pin_weld_ids

SCOOP_PITCH = math.radians(30)  # rad, bowl tip-down while in the container
PLUNGE_DEPTH = 0.014  # m, bowl bottom (at its centre) below the container's rim while sweeping
PLUG_CLEARANCE = 0.001  # m, the bowl's tip above a stock's solid plug
HANDLE_CLEARANCE = 0.003  # m, handle above the rim where it crosses it
WALL_CLEARANCE = 0.003  # m, bowl tip short of the far wall
RIM_OVERHANG = 0.003  # m, a tin's rolled rim beyond its radius
ABOVE = 0.03  # m, bowl bottom above the rim before plunging and after levelling
DWELL = 0.2  # s, the bowl rests at the end of a sweep before the robot looks into it
SWEEP_SIDES = (0.0,) * 5  # m, line of each successive sweep (while too little came up)
MIN_SPOONFUL = 3  # particles the robot wants to see in the bowl
HEAP_DIAMETERS = 1.5  # particles up to this many diameters above the rim are in the spoonful
PIN_SLACK = 0.003  # m, tolerance of "inside the bowl" for pinning
SCOOP_VELOCITY = np.full(6, 0.25)  # rad/s, in the stock


def scoop_poses(
    world: World, spoon: str, container: str, heading: float, side: float = 0.0
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Spoon poses (origin = bowl bottom centre, rotation): above, down, swept, up, level.

    The bowl sweeps along ``heading`` (from the gripper's side to the far wall) as far as the
    handle clears the near rim and the tip the far wall, ``side`` (m) to the left of the axis.

    Raises:
        PrimitiveError: ``ik_unreachable`` when the container is too deep or narrow for it.
    """
    obj = world.objects[container]
    r_in = obj.size[0] / 2 - WALL
    r_out = obj.size[0] / 2 + RIM_OVERHANG
    half, _ = spoon_bowl(world.objects[spoon].size[1])
    sin, cos = math.sin(SCOOP_PITCH), math.cos(SCOOP_PITCH)
    depth = PLUNGE_DEPTH
    floor = world.stock_floor.get(container)
    if floor is not None:  # the bowl's tip stays clear of the stock's solid plug
        depth = min(depth, obj.size[2] - floor - PLUG_CLEARANCE - half * sin)
    start = (depth + HANDLE_CLEARANCE) / sin - r_out
    end = r_in - WALL_CLEARANCE - half * cos
    if start >= end:
        raise PrimitiveError("ik_unreachable", f"the spoon's bowl cannot sweep inside {container}")
    top = world.perceived_position(container) + np.array([0.0, 0.0, obj.size[2]])
    u = np.array([math.cos(heading), math.sin(heading), 0.0])
    top = top + side * np.array([-u[1], u[0], 0.0])
    tipped = spoon_rotation(heading, SCOOP_PITCH)
    level = spoon_rotation(heading, 0.0)
    down = np.array([0.0, 0.0, -depth])
    return [
        (top + u * start + np.array([0.0, 0.0, ABOVE]), tipped),
        (top + u * start + down, tipped),
        (top + u * end + down, tipped),
        (top + u * end + np.array([0.0, 0.0, ABOVE / 2]), tipped),
        (top + u * end + np.array([0.0, 0.0, ABOVE]), level),
    ]


def scoop(robot: Robot, container: str, spoon: str) -> None:
    """Scoop a spoonful out of ``container`` with the held ``spoon``.

    Raises:
        PrimitiveError: ``not_holding`` (the spoon is not in the gripper) and the motion
            reasons.
    """
    world = robot.world
    robot.expect_holding(spoon)
    offset = held_offset(world, spoon)
    position = world.perceived_position(container)
    radial = math.atan2(position[1], position[0])

    def plan(option: tuple[bool, float]) -> tuple[np.ndarray, list[np.ndarray], list[np.ndarray]]:
        fallback, delta = option
        heading = radial + math.radians(delta)
        return _sweeps(robot, spoon, container, heading, offset, fallback)

    options = [(f, d) for f in (False, True) for d in SPOON_HEADINGS]
    carry, sweeps, lifts = first_feasible(options, plan)
    inside = Allowed(held_touch=(container,))
    ids = stock_ids(world, spoon)
    heap = _heap(world, ids)
    robot.follow(carry, f"bringing {spoon} over {container}", glide=True)
    with robot.robust_contacts():
        for attempt, sweep in enumerate(sweeps):
            if attempt:  # back up out of the previous line, to where the first one began
                robot.follow(
                    sweeps[attempt - 1][::-1],
                    f"going back over {container}",
                    allowed=inside,
                    glide=True,
                )
            robot.follow(
                sweep, f"scooping {container}", allowed=inside, velocity=SCOOP_VELOCITY, glide=True
            )
            robot.wait(DWELL, f"scooping {container}", allowed=inside)
            if np.count_nonzero(bowl_contents(world, spoon, ids, heap=heap)) >= MIN_SPOONFUL:
                break
        pin_scooped(world, spoon)  # what lies in the bowl (heaped) as it starts to lift
        robot.follow(
            lifts[attempt], f"lifting {spoon} out of {container}", allowed=inside, glide=True
        )


def _sweeps(
    robot: Robot, spoon: str, container: str, heading: float, offset, fallback: bool
) -> tuple[np.ndarray, list[np.ndarray], list[np.ndarray]]:
    """The carry over the container, then one joint path per sweep line and its lift.

    Every sweep starts where the carry ends (over the first line), so going back up a sweep
    in reverse brings the arm there for the next one, on the same IK branch.
    """
    world = robot.world
    sweeps, lifts = [], []
    carry = None
    for side in SWEEP_SIDES:
        poses = scoop_poses(world, spoon, container, heading, side)
        poses = [tcp_for(p, r, offset) for p, r in poses]
        if carry is None:
            carry = robot.paths.carry_path(
                *poses[0], f"bringing {spoon} over {container}", fallback=fallback
            )
            legs = poses[1:3]
        else:
            legs = poses[0:3]
        sweep = robot.paths.pose_path(legs, f"scooping {container}", carry[-1])
        lifts.append(robot.paths.pose_path(poses[3:], f"lifting {spoon}", sweep[-1]))
        sweeps.append(sweep)
    return carry, sweeps, lifts


def stock_ids(world: World, spoon: str) -> np.ndarray:
    """Body ids of the particles the spoon can pin (the stock particles)."""
    return np.array(sorted(pin_weld_ids(world.model, spoon)), dtype=int)


def bowl_contents(
    world: World,
    spoon: str,
    bodies: np.ndarray,
    slack: float = PIN_SLACK,
    heap: float = 0.0,
) -> np.ndarray:
    """Which of ``bodies`` (particle ids) lie inside ``spoon``'s bowl now, mask.

    Args:
        world: The world.
        spoon: The spoon's simulation name.
        bodies: Particle body ids.
        slack: Tolerance on every side, m.
        heap: Extra height above the rim that still counts (a heaped spoonful), m.
    """
    pos, rot = world.pose(spoon)
    space = cavity_of(world, spoon).heaped(heap)
    return in_cavity(world.data.xpos[bodies], pos, rot, space, slack)


def pin_scooped(world: World, spoon: str) -> int:
    """Pin every stock particle lying in the bowl to the spoon; returns how many."""
    welds = pin_weld_ids(world.model, spoon)
    if not welds:
        return 0
    bodies = np.array(sorted(welds))
    inside = bodies[bowl_contents(world, spoon, bodies, heap=_heap(world, bodies))]
    for body in inside:
        engage_weld(world.model, world.data, welds[int(body)])
    return len(inside)


def _heap(world: World, bodies: np.ndarray) -> float:
    """How high a spoonful of these particles may heap above the bowl, m."""
    radius = float(np.max(world.model.geom_size[world.model.body_geomadr[bodies], 0]))
    return HEAP_DIAMETERS * 2 * radius

"""Mixing in physics: stir with the spoon, dip the tea bag, swirl the cup.

* **Stir**: the held spoon comes over the cup pitched :data:`STIR_PITCH` (bowl down, handle up
  over the rim), goes straight down until its bowl's lowest point is :data:`STIR_FLOOR_GAP`
  above the cup's floor (through the whole content, however shallow), goes
  round :data:`STIR_TURNS` times (:data:`STIR_RATE` rev/s) along the ellipse that keeps the
  bowl :data:`STIR_CLEARANCE` from the cup's wall all round (:func:`stir_path`: a stir that
  reaches the whole content, not only its middle) and comes out: up the cup's axis until the
  bowl is just inside the rim, tipped there to :data:`DRAIN_PITCH` (past upright: the bowl's
  tip ledge, on which content rides up as in a pocket, then slopes out of the bowl, so what
  the bowl lifted falls back into the cup, as a spoon is tipped off over the cup) and lifted
  out tipped (:func:`drain_path`).
* **Dip**: the held tea bag (by its tag) comes over the cup, goes down until the fingers are
  just above the rim, moves up and down :data:`DIP_STROKES` times (:data:`DIP_AMPLITUDE`) and
  comes up until the pouch clears the rim.
* **Swirl**: the held cup is lowered to :data:`SWIRL_HEIGHT` above its area and gyrated
  :data:`SWIRL_TURNS` times: moved in horizontal circles (radius :data:`SWIRL_RADIUS`) while
  tilted :data:`SWIRL_TILT` toward the way it is going, so that its low side runs round and
  the content follows it (as a glass is swirled).

Whether the drink got mixed is read afterwards from what happened (the goal trace, see
:mod:`skillkg_env.sim.goals.trace`), not from these motions having run.
"""

from __future__ import annotations

import math

import numpy as np

from skillkg_env.sim.frames import axis_rotation, yaw_of, yaw_rotation
from skillkg_env.sim.motion.robot import Allowed, Robot
from skillkg_env.sim.primitives.candidates import first_feasible
from skillkg_env.sim.primitives.geometry import SPOON_HEADINGS, held_offset, spoon_rotation, tcp_for
from skillkg_env.sim.robot.model import PAD_HALF_HEIGHT
from skillkg_env.sim.world.build import World
from skillkg_env.sim.world.objects import spoon_bowl
from skillkg_env.sim.world.queries import cavity_of
from skillkg_env.sim.world.scene import TABLE_TOP_Z, area_position

STIR_PITCH = math.radians(70)  # rad, spoon handle above horizontal while stirring
STIR_FLOOR_GAP = 0.004  # m, the bowl's lowest point above the cup's floor while stirring
STIR_CLEARANCE = 0.006  # m, the bowl's least distance from the cup's wall (3 perception sigmas)
MIN_STIR_RADIUS = 0.003  # m, the smallest semi-axis of a stirring path
STIR_TURNS = 3  # revolutions
STIR_RATE = 2.0  # rev/s
STIR_ABOVE = 0.03  # m, bowl bottom above the rim before going in and after coming out
CIRCLE_POINTS = 16  # poses per revolution
# rad, the spoon's roll about its handle as it leaves the cup: its bowl's opening turned 10 deg
# past sideways, so the groove between the tip ledge and the lower side rim slopes out of it
DRAIN_ROLL = math.radians(-100)
DRAIN_RIM_GAP = 0.005  # m, the tipped bowl's highest point below the rim (it drains inside)
DRAIN_STEP = math.radians(5)  # rad, roll between the poses of the tip (the bowl stays put)
MIN_JOINT_SPEED = 0.05  # rad/s, floor of the per-joint limits of timed circles
DIP_STROKES = 3  # up-and-down strokes
DIP_AMPLITUDE = 0.03  # m
DIP_RIM_CLEARANCE = 0.005  # m, fingers' lowest point above the rim at the bottom of a stroke
DIP_VELOCITY = np.full(6, 0.8)  # rad/s
SWIRL_HEIGHT = 0.03  # m, cup bottom above the table while swirling
SWIRL_RADIUS = 0.015  # m
SWIRL_TURNS = 3  # revolutions
SWIRL_RATE = 1.2  # rev/s
#: rad, the cup's tilt toward its motion while swirling. Selected on the prior templates' swirl
#: cases only (Stir_Soda_c's ground truth, Stir_Milk_a swirled; seeds 0-4): the largest least
#: agitation over 14/18/20/22 deg was 0.92/1.66/1.70/1.88 s (threshold 1.5 s); at 14 deg a
#: single packed layer of particles stayed jammed against the wall (seed 2).
SWIRL_TILT = math.radians(22)


def stir(robot: Robot, spoon: str, cup: str) -> None:
    """Stir ``cup``'s content with the held ``spoon`` (see the module docstring)."""
    robot.expect_holding(spoon)
    world = robot.world
    offset = held_offset(world, spoon)
    mouth = world.perceived_site(cup, "mouth")
    radial = math.atan2(mouth[1], mouth[0])
    above = mouth + np.array([0.0, 0.0, STIR_ABOVE])
    space = cavity_of(world, cup)
    floor = mouth[2] - world.objects[cup].size[2] + space.center[2] - space.half_extents[2]
    cup_body = world.model.body(world.body(cup)).name  # the spoon may touch it going out

    def plan(option: tuple[float, bool, float]) -> tuple[np.ndarray, ...]:
        roll, fallback, delta = option
        heading = radial + math.radians(delta)
        rot = spoon_rotation(heading, STIR_PITCH)
        low = float(np.min(_bowl_corners(world, spoon) @ rot.T[:, 2]))  # m, below the origin
        bottom = np.array([mouth[0], mouth[1], floor + STIR_FLOOR_GAP - low])
        circle = stir_path(world, spoon, cup, heading, rot, bottom)
        carry = robot.paths.carry_path(
            *tcp_for(above, rot, offset), f"bringing {spoon} over {cup}", fallback=fallback
        )
        down = robot.paths.pose_path([tcp_for(bottom, rot, offset)], "lowering", carry[-1])
        stirring = robot.paths.pose_path(
            [tcp_for(p, rot, offset) for p in circle], f"stirring {cup}", down[-1]
        )
        drain = drain_path(world, spoon, heading, roll, circle[-1], mouth, bottom[2])
        rise = robot.paths.pose_path([tcp_for(*drain[1], offset)], "lifting", stirring[-1])
        checker = robot.paths.checker(robot.paths.transit_config(may_touch=(cup_body,)))
        poses = [tcp_for(p, r, offset) for p, r in [*drain[2:], (above, drain[-1][1])]]
        up = np.vstack([rise, robot.paths.pose_path(poses, "tipping", rise[-1], checker)[1:]])
        return carry, down, stirring, up

    rolls = (DRAIN_ROLL, -DRAIN_ROLL)  # the hand turns one way, or the other if that collides
    options = [(r, f, d) for r in rolls for f in (False, True) for d in SPOON_HEADINGS]
    carry, down, stirring, up = first_feasible(options, plan)
    inside = Allowed(held_touch=(cup,))
    robot.follow(carry, f"bringing {spoon} over {cup}", glide=True)
    robot.follow(down, f"lowering {spoon} into {cup}", allowed=inside, glide=True)
    speed = _joint_speed(stirring, STIR_TURNS / STIR_RATE)
    robot.follow(stirring, f"stirring {cup}", allowed=inside, velocity=speed, glide=True)
    robot.follow(up, f"lifting {spoon} out of {cup}", allowed=inside, glide=True)


def stir_path(
    world: World, spoon: str, cup: str, heading: float, rot: np.ndarray, bottom: np.ndarray
) -> list[np.ndarray]:
    """The spoon origin's path round the cup: an ellipse about ``bottom``.

    Its semi-axes along the spoon's ``heading`` and across it are the cup's inside radius less
    the bowl's horizontal reach that way (the spoon turned ``rot``) and less
    :data:`STIR_CLEARANCE`; :data:`STIR_TURNS` turns of :data:`CIRCLE_POINTS` poses each.
    """
    reach = _bowl_corners(world, spoon) @ rot.T
    u = np.array([math.cos(heading), math.sin(heading), 0.0])
    v = np.array([-u[1], u[0], 0.0])
    inside = cavity_of(world, cup).half_extents[0]
    semi = [
        max(inside - float(np.max(np.abs(reach @ axis))) - STIR_CLEARANCE, MIN_STIR_RADIUS)
        for axis in (u, v)
    ]
    return [
        bottom + semi[0] * math.cos(a) * u + semi[1] * math.sin(a) * v
        for a in np.linspace(0, 2 * math.pi * STIR_TURNS, CIRCLE_POINTS * STIR_TURNS + 1)
    ]


def drain_path(
    world: World,
    spoon: str,
    heading: float,
    roll: float,
    end: np.ndarray,
    mouth: np.ndarray,
    low: float,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """The spoon origin's poses from the stir's ``end`` to its tip over the cup, rolled.

    Straight to the cup's axis (``mouth``'s x, y) at the height where the bowl, rolled
    ``roll`` rad about its handle (:data:`DRAIN_ROLL` one way or the other), has its highest
    point :data:`DRAIN_RIM_GAP` below the rim (never lower than ``low``, the stir's height),
    then rolled there by :data:`DRAIN_STEP` (the bowl turned about its origin, which the cup's
    width leaves room for).
    """
    rot = spoon_rotation(heading, STIR_PITCH)

    def rolled(angle: float) -> np.ndarray:
        return rot @ axis_rotation(np.array([1.0, 0.0, 0.0]), angle)

    high = float(np.max(_bowl_corners(world, spoon) @ rolled(roll).T[:, 2]))
    point = np.array([mouth[0], mouth[1], max(mouth[2] - DRAIN_RIM_GAP - high, low)])
    steps = max(1, math.ceil(abs(roll) / DRAIN_STEP))
    return [(end, rot)] + [(point, rolled(a)) for a in np.linspace(0.0, roll, steps + 1)]


def _bowl_corners(world: World, spoon: str) -> np.ndarray:
    """The corners of the spoon's bowl in the spoon's frame (origin: the bowl's bottom), m."""
    hx, hy = spoon_bowl(world.objects[spoon].size[1])
    thickness = world.objects[spoon].size[2]
    return np.array([[x, y, z] for x in (-hx, hx) for y in (-hy, hy) for z in (0, thickness)])


def _joint_speed(path: np.ndarray, duration: float) -> np.ndarray:
    """Per-joint speed limits that make a glided path last about ``duration`` s."""
    travel = np.sum(np.abs(np.diff(path, axis=0)), axis=0)
    return np.maximum(travel / max(duration, 1e-3), MIN_JOINT_SPEED)


def dip(robot: Robot, bag: str, cup: str) -> None:
    """Dip the held tea ``bag`` up and down in ``cup`` (see the module docstring)."""
    robot.expect_holding(bag)
    world = robot.world
    mouth = world.perceived_site(cup, "mouth")
    tcp_pos, _ = robot.tcp()
    quat = robot.tcp_quat()
    pouch = world.site(f"{bag}/pouch")
    pouch_below = tcp_pos[2] - pouch[2]  # m, the pouch hangs this far below the tcp
    offset_xy = tcp_pos[:2] - pouch[:2]
    bottom = mouth[2] + DIP_RIM_CLEARANCE + PAD_HALF_HEIGHT
    top = mouth[2] + pouch_below + 0.02  # the pouch clears the rim
    centre = np.array([*(mouth[:2] + offset_xy), 0.0])
    strokes = []
    for _ in range(DIP_STROKES):
        strokes += [
            centre + np.array([0, 0, bottom]),
            centre + np.array([0, 0, bottom + DIP_AMPLITUDE]),
        ]
    strokes += [centre + np.array([0, 0, top])]
    carry = robot.paths.carry_path(
        centre + np.array([0.0, 0.0, top]), quat, f"bringing {bag} over {cup}"
    )
    dipping = robot.paths.pose_path([(p, quat) for p in strokes], f"dipping {bag}", carry[-1])
    robot.follow(carry, f"bringing {bag} over {cup}", glide=True)
    inside = Allowed(held_touch=(cup,))
    robot.follow(dipping, f"dipping {bag} in {cup}", allowed=inside, velocity=DIP_VELOCITY)


def gyration(centre: np.ndarray, level: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """The cup's poses (base position, rotation) of a swirl from ``centre``, upright ``level``.

    Circles of :data:`SWIRL_RADIUS` from ``centre`` (its first point), the cup tilted
    :data:`SWIRL_TILT` toward its motion (the tilt eased in over the first quarter turn and
    out over the last).
    """
    total = 2 * math.pi * SWIRL_TURNS
    ease = math.pi / 2
    poses = []
    for a in np.linspace(0, total, CIRCLE_POINTS * SWIRL_TURNS + 1):
        position = centre + SWIRL_RADIUS * np.array([math.cos(a) - 1.0, math.sin(a), 0.0])
        tilt = SWIRL_TILT * min(1.0, a / ease, (total - a) / ease)
        radial = np.array([math.cos(a), math.sin(a), 0.0])
        poses.append((position, axis_rotation(radial, -tilt) @ level))
    return poses


def swirl(robot: Robot, cup: str, area: str) -> None:
    """Swirl the held ``cup`` in small circles above ``area`` (see the module docstring)."""
    robot.expect_holding(cup)
    world = robot.world
    offset = held_offset(world, cup)
    pos, rotation = world.pose(cup)
    level = yaw_rotation(yaw_of(rotation))
    centre = area_position(area)
    centre[:2] = pos[:2] if np.linalg.norm(pos[:2] - centre[:2]) < 0.1 else centre[:2]
    centre[2] = TABLE_TOP_Z + SWIRL_HEIGHT
    carry = robot.paths.carry_path(*tcp_for(centre, level, offset), f"bringing {cup} down")
    swirling = robot.paths.pose_path(
        [tcp_for(p, r, offset) for p, r in gyration(centre, level)], "swirling", carry[-1]
    )
    robot.follow(carry, f"bringing {cup} over {area}", glide=True)
    speed = _joint_speed(swirling, SWIRL_TURNS / SWIRL_RATE)
    robot.follow(swirling, f"swirling {cup}", velocity=speed, glide=True)

"""Mixing in physics: stir with the spoon, dip the tea bag, swirl the cup.

* **Stir**: the held spoon comes over the cup pitched :data:`STIR_PITCH` (bowl down, handle up
  over the rim), goes straight down until its bowl is :data:`STIR_DEPTH` below the rim, circles
  :data:`STIR_TURNS` times (radius :data:`STIR_RADIUS`, :data:`STIR_RATE` rev/s) and comes out.
* **Dip**: the held tea bag (by its tag) comes over the cup, goes down until the fingers are
  just above the rim, moves up and down :data:`DIP_STROKES` times (:data:`DIP_AMPLITUDE`) and
  comes up until the pouch clears the rim.
* **Swirl**: the held cup is lowered to :data:`SWIRL_HEIGHT` above its area and moved in
  :data:`SWIRL_TURNS` horizontal circles (radius :data:`SWIRL_RADIUS`), upright.

Whether the drink got mixed is read afterwards from what happened (the goal trace, see
:mod:`skillkg_env.sim.goals`), not from these motions having run.
"""

from __future__ import annotations

import math

import numpy as np

from skillkg_env.sim.primitives_geometry import held_offset, tcp_for, yaw_of
from skillkg_env.sim.primitives_motion import Allowed, PrimitiveError, Robot
from skillkg_env.sim.scene import TABLE_TOP_Z, area_position
from skillkg_env.sim.world import World

STIR_PITCH = math.radians(70)  # rad, spoon handle above horizontal while stirring
STIR_DEPTH = 0.06  # m, bowl bottom (its centre) below the cup's rim
STIR_RADIUS = 0.01  # m, radius of the bowl's circle
STIR_TURNS = 3  # revolutions
STIR_RATE = 2.0  # rev/s
STIR_ABOVE = 0.03  # m, bowl bottom above the rim before going in and after coming out
CIRCLE_POINTS = 16  # poses per revolution
MIN_JOINT_SPEED = 0.05  # rad/s, floor of the per-joint limits of timed circles
HEADINGS = (0.0, 30.0, -30.0, 60.0, -60.0)  # deg, spoon headings tried, from radial
DIP_STROKES = 3  # up-and-down strokes
DIP_AMPLITUDE = 0.03  # m
DIP_RIM_CLEARANCE = 0.005  # m, fingers' lowest point above the rim at the bottom of a stroke
PAD_REACH = 0.016  # m, the pads below the tcp
DIP_VELOCITY = np.full(6, 0.8)  # rad/s
SWIRL_HEIGHT = 0.03  # m, cup bottom above the table while swirling
SWIRL_RADIUS = 0.015  # m
SWIRL_TURNS = 3  # revolutions
SWIRL_RATE = 1.2  # rev/s


def _check_holding(robot: Robot, name: str) -> None:
    if robot.holding() != name:
        raise PrimitiveError("not_holding", f"{name} is not in the gripper")


def _circle_speed(radius: float, rate: float) -> float:
    return 2 * math.pi * radius * rate  # m/s along the circle


def _spoon_rotation(heading: float, pitch: float) -> np.ndarray:
    yaw = heading + math.pi  # the handle (+x) points back toward the gripper
    c, s = math.cos(yaw), math.sin(yaw)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    cp, sp = math.cos(-pitch), math.sin(-pitch)
    return rz @ np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])


def _mouth(world: World, cup: str) -> np.ndarray:
    return world.site(f"{cup}/mouth") + world.perception_error.get(cup, 0.0)


def stir(robot: Robot, spoon: str, cup: str) -> None:
    """Stir ``cup``'s content with the held ``spoon`` (see the module docstring)."""
    _check_holding(robot, spoon)
    world = robot.world
    offset = held_offset(world, spoon)
    mouth = _mouth(world, cup)
    radial = math.atan2(mouth[1], mouth[0])
    failures = []
    for fallback, delta in [(f, d) for f in (False, True) for d in HEADINGS]:
        rot = _spoon_rotation(radial + math.radians(delta), STIR_PITCH)
        above = mouth + np.array([0.0, 0.0, STIR_ABOVE])
        bottom = mouth + np.array([0.0, 0.0, -STIR_DEPTH])
        circle = [
            bottom + STIR_RADIUS * np.array([math.cos(a), math.sin(a), 0.0])
            for a in np.linspace(0, 2 * math.pi * STIR_TURNS, CIRCLE_POINTS * STIR_TURNS + 1)
        ]
        try:
            carry = robot.paths.carry_path(
                *tcp_for(above, rot, offset), f"bringing {spoon} over {cup}", fallback=fallback
            )
            down = robot.paths.pose_path([tcp_for(bottom, rot, offset)], "lowering", carry[-1])
            stirring = robot.paths.pose_path(
                [tcp_for(p, rot, offset) for p in circle], f"stirring {cup}", down[-1]
            )
            up = robot.paths.pose_path([tcp_for(above, rot, offset)], "lifting", stirring[-1])
        except PrimitiveError as error:
            failures.append(error)
            continue
        break
    else:
        raise failures[0]
    inside = Allowed(held_touch=(cup,))
    robot.follow(carry, f"bringing {spoon} over {cup}", glide=True)
    robot.follow(down, f"lowering {spoon} into {cup}", allowed=inside, glide=True)
    speed = _joint_speed(stirring, STIR_TURNS / STIR_RATE)
    robot.follow(stirring, f"stirring {cup}", allowed=inside, velocity=speed, glide=True)
    robot.follow(up, f"lifting {spoon} out of {cup}", allowed=inside, glide=True)


def _joint_speed(path: np.ndarray, duration: float) -> np.ndarray:
    """Per-joint speed limits that make a glided path last about ``duration`` s."""
    travel = np.sum(np.abs(np.diff(path, axis=0)), axis=0)
    return np.maximum(travel / max(duration, 1e-3), MIN_JOINT_SPEED)


def dip(robot: Robot, bag: str, cup: str) -> None:
    """Dip the held tea ``bag`` up and down in ``cup`` (see the module docstring)."""
    _check_holding(robot, bag)
    world = robot.world
    mouth = _mouth(world, cup)
    tcp_pos, tcp_rot = robot.tcp()
    quat = robot.tcp_quat()
    pouch = world.site(f"{bag}/pouch")
    pouch_below = tcp_pos[2] - pouch[2]  # m, the pouch hangs this far below the tcp
    offset_xy = tcp_pos[:2] - pouch[:2]
    bottom = mouth[2] + DIP_RIM_CLEARANCE + PAD_REACH
    top = mouth[2] + pouch_below + 0.02  # the pouch clears the rim
    centre = np.array([*(mouth[:2] + offset_xy), 0.0])
    strokes = []
    for _ in range(DIP_STROKES):
        strokes += [
            centre + np.array([0, 0, bottom]),
            centre + np.array([0, 0, bottom + DIP_AMPLITUDE]),
        ]
    strokes += [centre + np.array([0, 0, top])]
    try:
        carry = robot.paths.carry_path(
            centre + np.array([0.0, 0.0, top]), quat, f"bringing {bag} over {cup}"
        )
        dipping = robot.paths.pose_path([(p, quat) for p in strokes], f"dipping {bag}", carry[-1])
    except PrimitiveError:
        raise
    del tcp_rot
    robot.follow(carry, f"bringing {bag} over {cup}", glide=True)
    inside = Allowed(held_touch=(cup,))
    robot.follow(dipping, f"dipping {bag} in {cup}", allowed=inside, velocity=DIP_VELOCITY)


def swirl(robot: Robot, cup: str, area: str) -> None:
    """Swirl the held ``cup`` in small circles above ``area`` (see the module docstring)."""
    _check_holding(robot, cup)
    world = robot.world
    offset = held_offset(world, cup)
    pos, rotation = world.pose(cup)
    yaw = yaw_of(rotation)
    c, s = math.cos(yaw), math.sin(yaw)
    level = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    centre = area_position(area)
    centre[:2] = pos[:2] if np.linalg.norm(pos[:2] - centre[:2]) < 0.1 else centre[:2]
    centre[2] = TABLE_TOP_Z + SWIRL_HEIGHT
    circle = [
        centre + SWIRL_RADIUS * np.array([math.cos(a) - 1.0, math.sin(a), 0.0])
        for a in np.linspace(0, 2 * math.pi * SWIRL_TURNS, CIRCLE_POINTS * SWIRL_TURNS + 1)
    ]
    carry = robot.paths.carry_path(*tcp_for(centre, level, offset), f"bringing {cup} down")
    swirling = robot.paths.pose_path(
        [tcp_for(p, level, offset) for p in circle], "swirling", carry[-1]
    )
    robot.follow(carry, f"bringing {cup} over {area}", glide=True)
    speed = _joint_speed(swirling, SWIRL_TURNS / SWIRL_RATE)
    robot.follow(swirling, f"swirling {cup}", velocity=speed, glide=True)

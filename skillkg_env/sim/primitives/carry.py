"""Pick and place in physics: grasp an object and lift it; put it on an area or into the cup.

Pick: plan to :data:`APPROACH_HEIGHT` above the grasp point (:func:`grasp_point`), come
straight down slowly, close the fingers, weld the object once both pads touch it (the grasp
abstraction of :class:`~skillkg_env.sim.motion.robot.Robot`), lift straight up.

Place on an area: carry the object above a free spot of the area (its own start spot when it
came from there), lower it until its base is :data:`PLACE_CLEARANCE` above the table, release,
retreat. Place in a container (a tea bag into the cup): lower the held object into the opening
as far as the fingers stay :data:`RIM_CLEARANCE` above the rim, release, retreat. Afterwards
the object must be resting where it was put (within :data:`PLACED_TILT` of upright on the area,
or inside the container), else the step fails as ``dropped``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from skillkg_env.sim.frames import yaw_of, yaw_rotation
from skillkg_env.sim.motion.errors import PrimitiveError
from skillkg_env.sim.motion.robot import (
    CARRY_VELOCITY,
    SLOW_ACCELERATION,
    SLOW_VELOCITY,
    Allowed,
    Robot,
)
from skillkg_env.sim.primitives.candidates import first_feasible
from skillkg_env.sim.primitives.geometry import Grasp, grasps, held_offset, tcp_for
from skillkg_env.sim.robot.model import PAD_HALF_HEIGHT
from skillkg_env.sim.world.objects import spoon_bowl
from skillkg_env.sim.world.queries import point_inside, upright
from skillkg_env.sim.world.scene import AREA_SIZE, TABLE_TOP_Z, area_position

APPROACH_HEIGHT = 0.12  # m, pre-grasp and pre-place height above the target
LIFT_HEIGHT = 0.15  # m, lift after a grasp
PLACE_CLEARANCE = 0.004  # m, object base above the table when released
RIM_CLEARANCE = 0.006  # m, pads' lowest point above a container's rim when dropping in
DROP_HEIGHT = 0.03  # m, a dropped-in object's lowest point above the rim before lowering
SETTLE_TIME = 0.4  # s, after a release, before judging where the object rests
# rad, the most a placed object may tilt for the place to count as done: stricter than the
# goal's upright (skillkg_env.sim.goals.trace.UPRIGHT_TILT, 25 deg), so that an object the
# robot placed is never one the goal finds knocked over
PLACED_TILT = math.radians(20)
LANDED_SLACK = 0.01  # m, tolerance of "the dropped-in object's base lies in the container"
LOWERING_MARGIN = 0.003  # m, arm clearance checked while lowering (flat objects' pads go low)
PLACE_TURNS = (0.0, 45.0, -45.0, 90.0, -90.0)  # deg, turns of a held object tried to place it
SPOT_STEP = 0.035  # m, spacing of the candidate spots of an area
SPOT_MARGIN = 0.01  # m, clearance between objects on an area
KETTLE_REACH = 0.05  # m, the kettle's spout and handle beyond its body radius


def footprint(robot: Robot, name: str) -> tuple[np.ndarray, np.ndarray, float]:
    """Object ``name``'s base as a capsule on the table: two end points (x, y) and a radius.

    Round and boxy objects (boxes and bags: their diagonal) are circles (both ends at the
    centre); the spoon is its handle's
    segment widened by half the bowl; the kettle's circle reaches its spout and handle.
    """
    obj = robot.world.objects[name]
    x, y, _ = obj.size
    pos = robot.world.perceived_position(name)[:2]
    _, rotation = robot.world.pose(name)
    if obj.kind == "spoon":
        axis = rotation[:2, 0]
        half_bowl, _ = spoon_bowl(y)
        return pos, pos + axis * (x - 2 * half_bowl), y / 2
    if obj.kind == "kettle":
        return pos, pos, x / 2 + KETTLE_REACH
    if obj.kind in ("box", "bag"):
        return pos, pos, math.hypot(x, y) / 2
    return pos, pos, x / 2


def _distance(point: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance from ``point`` to the segment ``a``-``b`` (x, y), m."""
    ab = b - a
    t = 0.0 if not np.any(ab) else float(np.clip(np.dot(point - a, ab) / np.dot(ab, ab), 0, 1))
    return float(np.linalg.norm(point - (a + t * ab)))


def pick(robot: Robot, name: str) -> None:
    """Grasp object ``name`` where it is and lift it.

    Raises:
        PrimitiveError: ``grasp_failed`` (hand not empty, or the pads miss the object) and
            the motion reasons.
    """
    if robot.holding() is not None:
        raise PrimitiveError("grasp_failed", f"the gripper already holds {robot.holding()}")

    def approach(grasp: Grasp) -> Grasp:
        above = grasp.point + grasp.retreat * APPROACH_HEIGHT
        robot.move_to(above, grasp.quat, f"approaching {name}")
        return grasp

    def last_or_none(failures: list[PrimitiveError]) -> PrimitiveError:
        return failures[-1] if failures else PrimitiveError("ik_unreachable", f"no grasp of {name}")

    grasp = first_feasible(
        grasps(robot.world, name),
        approach,
        retry_on=("ik_unreachable", "plan_failed"),
        report=last_or_none,
    )
    quat = grasp.quat
    robot.move_line(grasp.point, quat, f"reaching {name}", allowed=Allowed(touch=(name,)))
    robot.grasp(name)
    lift = Allowed(held_touch=("table", *robot.world.objects), touch=(name,))
    robot.move_line(
        grasp.point + np.array([0.0, 0.0, LIFT_HEIGHT]), quat, f"lifting {name}", allowed=lift
    )


def free_spot(robot: Robot, name: str, area: str, preferred: np.ndarray | None) -> np.ndarray:
    """A spot of ``area`` where object ``name`` fits beside what is already there (x, y)."""
    centre = area_position(area)[:2]
    half = np.asarray(AREA_SIZE) / 2
    _, _, radius = footprint(robot, name)
    offsets = [np.zeros(2)]
    for ring in (1, 2):
        for k in range(8 * ring):
            angle = 2 * math.pi * k / (8 * ring)
            offsets.append(ring * SPOT_STEP * np.array([math.cos(angle), math.sin(angle)]))
    candidates = [centre + o for o in offsets]
    if preferred is not None and np.all(np.abs(preferred - centre) <= half):
        candidates.insert(0, np.asarray(preferred, dtype=float))
    others = [footprint(robot, other) for other in robot.world.objects if other != name]
    for spot in candidates:
        inside = np.all(np.abs(spot - centre) <= half - radius * 0.5)
        clear = all(_distance(spot, a, b) >= radius + r + SPOT_MARGIN for a, b, r in others)
        if inside and clear:
            return spot
    raise PrimitiveError("collision", f"no free spot for {name} on {area}")


def on_area(robot: Robot, name: str, area: str) -> bool:
    """Whether object ``name`` rests on ``area``: base centre inside it, on the table, upright."""
    pos, _ = robot.world.pose(name)
    inside = np.all(np.abs(pos[:2] - area_position(area)[:2]) <= np.asarray(AREA_SIZE) / 2)
    placed = upright(robot.world, name, PLACED_TILT)
    return bool(inside and abs(pos[2] - TABLE_TOP_Z) < 0.01 and placed)


def place_on(robot: Robot, name: str, area: str, preferred: np.ndarray | None = None) -> None:
    """Put the held object ``name`` down on ``area`` (see the module docstring).

    The object goes down as it is held, else turned about the vertical by one of
    :data:`PLACE_TURNS` (another wrist pose): the first whose carry and lowering keep the arm
    clear of everything (the held object may touch the table).
    """
    robot.expect_holding(name)
    world = robot.world
    spot = free_spot(robot, name, area, preferred)
    offset = held_offset(world, name)
    _, rotation = world.pose(name)
    base = np.array([*spot, TABLE_TOP_Z + PLACE_CLEARANCE])
    config = robot.paths.transit_config(may_touch=("table",))
    checker = robot.paths.checker(dataclasses.replace(config, margin=LOWERING_MARGIN))

    def plan(turn: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        level = yaw_rotation(yaw_of(rotation) + math.radians(turn))
        above_pos, quat = tcp_for(base + np.array([0.0, 0.0, APPROACH_HEIGHT]), level, offset)
        down_pos, _ = tcp_for(base, level, offset)
        carry = robot.paths.carry_path(above_pos, quat, f"carrying {name} to {area}")
        lowering = robot.paths.pose_path([(down_pos, quat)], f"lowering {name}", carry[-1], checker)
        return carry, lowering, down_pos, quat

    carry, lowering, down_pos, quat = first_feasible(PLACE_TURNS, plan)
    robot.follow(carry, f"carrying {name} to {area}", velocity=CARRY_VELOCITY, glide=True)
    robot.follow(
        lowering,
        f"lowering {name}",
        allowed=Allowed(held_touch=("table",)),
        velocity=SLOW_VELOCITY,
        acceleration=SLOW_ACCELERATION,
        glide=True,
    )
    robot.release()
    robot.move_line(
        down_pos + np.array([0.0, 0.0, APPROACH_HEIGHT]),
        quat,
        "retreating",
        allowed=Allowed(touch=(name,)),
    )
    robot.wait(SETTLE_TIME, "letting it settle")
    if not on_area(robot, name, area):
        raise PrimitiveError("dropped", f"{name} does not rest upright on {area}")


def place_in(robot: Robot, name: str, container: str) -> None:
    """Drop the held object ``name`` into ``container`` (see the module docstring)."""
    robot.expect_holding(name)
    world = robot.world
    offset = held_offset(world, name)
    _, rotation = world.pose(name)
    mouth = world.perceived_site(container, "mouth")
    tcp_pos, _ = robot.tcp()
    lowest = _lowest_point(robot, name)
    drop = tcp_pos[2] - lowest  # m, tcp above the held object's lowest point
    start = mouth + np.array([0.0, 0.0, DROP_HEIGHT + drop])
    bottom = mouth[2] + RIM_CLEARANCE + PAD_HALF_HEIGHT
    level = yaw_rotation(yaw_of(rotation))
    obj_pos, _ = world.pose(name)
    # Centre the object's footprint (its base frame origin) over the opening.
    shift = mouth[:2] - obj_pos[:2]
    above, quat = tcp_for(obj_pos + np.array([*shift, start[2] - tcp_pos[2]]), level, offset)
    robot.carry_to(above, quat, f"carrying {name} over {container}")
    robot.move_line(
        [above[0], above[1], max(bottom, above[2] - drop)],
        quat,
        f"lowering {name} into {container}",
        allowed=Allowed(held_touch=(container,)),
    )
    robot.release()
    robot.move_line(
        [above[0], above[1], above[2]], quat, "retreating", allowed=Allowed(touch=(name,))
    )
    robot.wait(SETTLE_TIME, "letting it settle")
    if not point_inside(world, world.pose(name)[0], container, LANDED_SLACK):
        raise PrimitiveError("dropped", f"{name} did not land inside {container}")


def _lowest_point(robot: Robot, name: str) -> float:
    """World height of object ``name``'s lowest point (corners of its geoms' boxes), m."""
    model, data = robot.model, robot.data
    geoms = np.flatnonzero(model.geom_bodyid == robot.world.body(name))
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    low = np.inf
    for g in geoms:
        centre, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
        corners = (centre + signs * half) @ data.geom_xmat[g].reshape(3, 3).T
        low = min(low, float(np.min(corners[:, 2] + data.geom_xpos[g][2])))
    return low

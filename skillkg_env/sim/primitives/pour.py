"""Pouring in physics: tip the held container (or the spoon) so that its content falls into the cup.

The held object comes upright beside the cup (:data:`SIDE_GAP` clear of its wall, its bottom
above the rim), swings over so that its ``mouth`` site is :data:`POUR_HEIGHT` above the cup's
rim while tipping to :data:`ENTRY_TILT`, then tips on about the fixed mouth to its pour angle
(:data:`POUR_TILT`, the spoon rolls :data:`SPOON_ROLL` about its handle), holds it
(:data:`HOLD_TIME`), and goes back the same way. The tilt axis is the fingers' closing axis
(the spoon's: its handle), so the wrist does the tipping; containers that pour from one side
(the kettle's spout, a package opening at its +x edge such as the carton's) are turned to face
the cup, round ones try the sides in :data:`SIDES` until one is reachable. A package is held
its container model's ``pour_back`` short of the cup's axis.

Nothing is decided here about what got poured: the particles fall or stay by physics, and the
goal checks count them. As a step (:func:`pour_and_check`), a stream that mostly missed every
container (more than :data:`SPILL_FRACTION` of what left) fails as ``spilled``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from skillkg_env.sim.frames import axis_rotation, yaw_of, yaw_rotation
from skillkg_env.sim.motion.errors import PrimitiveError
from skillkg_env.sim.motion.robot import CARRY_VELOCITY, Allowed, Robot
from skillkg_env.sim.primitives.candidates import first_feasible
from skillkg_env.sim.primitives.geometry import held_offset, pour_forward, tcp_for
from skillkg_env.sim.robot.planning import CheckerConfig
from skillkg_env.sim.world.build import World
from skillkg_env.sim.world.queries import contents, inside, spilled
from skillkg_env.sim.world.welds import release_pins

POUR_HEIGHT = 0.04  # m, the mouth above the cup's rim while pouring
# The mouth this far short of the cup's axis, m, tried in order: the stream leaves with some
# speed toward the cup's far side (a kettle's more than a spoon's). A package's comes from its
# catalogue container model (pour_back).
POUR_BACK = {"kettle": (0.045, 0.035, 0.055), "spoon": (0.02, 0.01)}
DEFAULT_BACK = (0.015, 0.005)  # m
SAMPLE_SPACING = 0.01  # m, spacing of the points checked against the rim
RIM_MARGIN = 0.012  # m, every part of the held object over the cup stays this far above the rim
POUR_TILT = {
    "kettle": math.radians(115),
    "spoon": math.radians(100),
    "bag": math.radians(90),
}  # rad, by kind
DEFAULT_TILT = math.radians(170)  # rad, containers (nearly upside down)
HOLD_TIME = {"kettle": 1.2, "spoon": 0.4}  # s, by kind
DEFAULT_HOLD = 2.0  # s, containers (a narrow neck empties slowly)
TILT_STEP = math.radians(10)  # rad, between the poses of the tipping motion
SIDES = (0.0, math.pi / 2, -math.pi / 2, math.pi)  # rad, pour directions tried, from radial
SPILL_FRACTION = 0.5  # a pour that lands more than this share of what left outside: spilled
SETTLE_TIME = 0.3  # s, after a pour, before counting where its particles landed
POUR_VELOCITY = np.full(6, 1.0)  # rad/s, joint speed limit while tipping
SPOON_VELOCITY = np.full(6, 1.5)  # rad/s, tipping the spoon (its spoonful drops at once)
RETURN_VELOCITY = np.full(6, 1.5)  # rad/s, tipping back (nothing left to spill)
POUR_ACCELERATION = np.full(6, 3.0)  # rad/s^2
RETURN_ACCELERATION = np.full(6, 4.0)  # rad/s^2
# Rocking: after tipping fully, tip back to the low angle and forward again, so that particles
# caught in a corner of the opening (a can's top, a bottle's shoulder) roll out.
ROCK_LOW: dict[str, float] = {}  # rad, by kind (the kettle and the spoon do not rock)
DEFAULT_ROCK_LOW = math.radians(115)  # rad, containers
ROCK_CYCLES = 2
ROCK_VELOCITY = np.full(6, 1.2)  # rad/s
POUR_MARGIN = 0.005  # m, clearance demanded of the arm and the held object while pouring


def _upright_yaw(world: World, name: str, direction: float, forward: np.ndarray) -> float:
    """The held object's yaw for a pour toward ``direction`` with its ``forward`` side first."""
    _, rotation = world.pose(name)
    current = yaw_of(rotation)
    yaw = direction - math.atan2(forward[1], forward[0])
    return current + math.remainder(yaw - current, 2 * math.pi)


def _poses(
    world: World,
    name: str,
    cup: str,
    direction: float,
    tilts: Sequence[float],
    forward: np.ndarray,
    back: float,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Object poses (base position, rotation) over the cup at each of ``tilts`` (rad).

    While it tips, the mouth stays above the cup's axis (``back`` short of it) and
    only comes down to :data:`POUR_HEIGHT` above the rim as far as every corner of the held
    object that is over the cup stays :data:`RIM_MARGIN` above the rim.
    """
    pos, rotation = world.pose(name)
    mouth_local = rotation.T @ (_mouth(world, name) - pos)
    d = np.array([math.cos(direction), math.sin(direction), 0.0])
    axis = np.cross([0.0, 0.0, 1.0], d)
    upright = yaw_rotation(_upright_yaw(world, name, direction, forward))
    cup_mouth = world.perceived_site(cup, "mouth")
    target = cup_mouth - d * back
    reach = world.objects[cup].size[0] / 2 + RIM_MARGIN
    corners = _extent(world, name) - mouth_local
    poses = []
    for tilt in tilts:
        rot = axis_rotation(axis, tilt) @ upright
        offsets = corners @ rot.T
        over = np.linalg.norm(target[:2] + offsets[:, :2] - cup_mouth[:2], axis=1) <= reach
        lowest = float(np.min(offsets[over, 2])) if np.any(over) else 0.0
        height = max(POUR_HEIGHT, RIM_MARGIN - lowest)
        mouth = target + np.array([0.0, 0.0, height])
        poses.append((mouth - rot @ mouth_local, rot))
    return poses


def _mouth(world: World, name: str) -> np.ndarray:
    """World position of what the held object pours from (its ``mouth``; a tea bag's pouch)."""
    site = "mouth" if world.objects[name].kind != "bag" else "pouch"
    return world.site(f"{name}/{site}")


def _extent(world: World, name: str) -> np.ndarray:
    """Points on the geoms' boxes of the held object and the gripper, in its frame, m.

    A grid at most :data:`SAMPLE_SPACING` apart over each box (long walls sampled along).
    """
    model, data = world.model, world.data
    bodies = {world.body(name), *world.index.gripper_body_ids}
    geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] in bodies]
    pos, rotation = world.pose(name)
    points = []
    for g in geoms:
        if model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0:
            continue
        centre, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
        axes = [np.linspace(-h, h, max(2, math.ceil(2 * h / SAMPLE_SPACING) + 1)) for h in half]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        corners = (centre + grid) @ data.geom_xmat[g].reshape(3, 3).T
        points.append((corners + data.geom_xpos[g] - pos) @ rotation)
    return np.concatenate(points)


def _directions(world: World, cup: str) -> list[float]:
    """Pour directions to try (rad, world): away from the robot first, then the sides."""
    cup_pos = world.perceived_site(cup, "mouth")
    radial = math.atan2(cup_pos[1], cup_pos[0])
    return [radial + side for side in SIDES]


def _pour_back(world: World, name: str) -> tuple[float, ...]:
    """How far short of the cup's axis the mouth is held, m, in the order to try."""
    obj = world.objects[name]
    if obj.container is not None:
        return obj.container.pour_back
    return POUR_BACK.get(obj.kind, DEFAULT_BACK)


def pour(robot: Robot, name: str, cup: str) -> None:
    """Pour the held object ``name``'s content into ``cup`` (see the module docstring).

    Raises:
        PrimitiveError: ``not_holding``, ``collision`` (into itself) and the motion reasons.
    """
    world = robot.world
    robot.expect_holding(name)
    if name == cup:
        raise PrimitiveError("collision", f"{name} cannot be poured into itself")
    kind = world.objects[name].kind
    tilt = POUR_TILT.get(kind, DEFAULT_TILT)
    offset = held_offset(world, name)
    checker = robot.paths.checker(CheckerConfig(margin=POUR_MARGIN, attached_body=f"{name}/"))
    tipped: dict[tuple, PrimitiveError | None] = {}  # whether a tipped pose has IK, by way
    options = [
        (forward, direction, back, fallback)
        for fallback in (False, True)
        for back in _pour_back(world, name)
        for forward in pour_forward(world, name, offset)
        for direction in _directions(world, cup)
    ]
    steps = max(2, math.ceil(tilt / TILT_STEP))
    tilts = [k / steps * tilt for k in range(steps + 1)]
    low = ROCK_LOW.get(kind, DEFAULT_ROCK_LOW if kind not in ("spoon", "kettle") else tilt)
    rock_tilts = [t for t in reversed(tilts) if t >= low]

    def plan(option: tuple) -> tuple[list, np.ndarray, np.ndarray, np.ndarray]:
        forward, direction, back, fallback = option

        def tcp_poses(angles: list[float]) -> list[tuple[np.ndarray, np.ndarray]]:
            object_poses = _poses(world, name, cup, direction, angles, forward, back)
            return [tcp_for(p, r, offset) for p, r in object_poses]

        poses = tcp_poses(tilts)
        key = (tuple(forward), direction, back)
        if key not in tipped:  # fail fast: the fully tipped pose needs a collision-free IK
            try:
                robot.paths.solve(*poses[-1], f"tipping {name} over {cup}", checker)
            except PrimitiveError as error:
                tipped[key] = error
                raise
            tipped[key] = None
        elif tipped[key] is not None:
            raise tipped[key]  # known unreachable (a repeated failure changes no report)
        carry = robot.paths.carry_path(*poses[0], f"bringing {name} over {cup}", fallback=fallback)
        tipping = robot.paths.pose_path(poses[1:], f"tipping {name} over {cup}", carry[-1], checker)
        rock = robot.paths.pose_path(
            tcp_poses(rock_tilts[1:]), f"rocking {name}", tipping[-1], checker
        )
        return poses, carry, tipping, rock

    def most_telling(failures: list[PrimitiveError]) -> PrimitiveError:
        return _most_telling(failures, f"no way to pour {name} into {cup}")

    poses, carry, tipping, rock = first_feasible(options, plan, report=most_telling)
    robot.follow(carry, f"bringing {name} over {cup}", velocity=CARRY_VELOCITY, glide=True)
    _tip_and_hold(robot, name, cup, kind, tipping, rock)
    lifted = poses[0][0] + np.array([0.0, 0.0, 0.05])
    robot.move_line(lifted, poses[0][1], f"lifting {name} away", allowed=Allowed(held_touch=(cup,)))


def _tip_and_hold(
    robot: Robot, name: str, cup: str, kind: str, tipping: np.ndarray, rock: np.ndarray
) -> None:
    """Tip the held object over the cup, hold (rocking it), and tip it back."""
    if kind == "spoon":  # the scoop's pins let go over the cup; the tipping decides
        release_pins(robot.model, robot.data, name)
    swing = Allowed(held_touch=(cup,))  # grazing the rim is no collision (the goal checks it)
    robot.follow(
        tipping,
        f"tipping {name} over {cup}",
        allowed=swing,
        velocity=SPOON_VELOCITY if kind == "spoon" else POUR_VELOCITY,
        acceleration=POUR_ACCELERATION,
        glide=True,
    )
    hold = HOLD_TIME.get(kind, DEFAULT_HOLD)
    robot.wait(hold / 2, f"pouring {name}", allowed=swing)
    if len(rock) > 1:
        rocking = np.concatenate([rock, rock[::-1][1:]] * ROCK_CYCLES)
        robot.follow(
            rocking,
            f"rocking {name}",
            allowed=swing,
            velocity=ROCK_VELOCITY,
            acceleration=POUR_ACCELERATION,
            glide=True,
        )
    robot.wait(hold / 2, f"pouring {name}", allowed=swing)
    robot.follow(
        tipping[::-1],
        f"tipping {name} back",
        allowed=swing,
        velocity=RETURN_VELOCITY,
        acceleration=RETURN_ACCELERATION,
        glide=True,
    )


def _most_telling(failures: list[PrimitiveError], fallback: str) -> PrimitiveError:
    """The failure to report when every option failed: a collision before unreachability."""
    for reason in ("plan_failed", "ik_unreachable"):
        for failure in failures:
            if failure.reason == reason:
                return failure
    return failures[0] if failures else PrimitiveError("ik_unreachable", fallback)


def pour_and_check(robot: Robot, name: str, cup: str) -> None:
    """The pour step: :func:`pour`, let the particles land, fail if most missed every container.

    Raises:
        PrimitiveError: ``spilled`` when more than :data:`SPILL_FRACTION` of the particles
            that left ``name`` landed outside every container; and as :func:`pour`.
    """
    world = robot.world
    ids = contents(world, name)
    before = spilled(world, ids).sum() if ids.size else 0
    pour(robot, name, cup)
    robot.wait(SETTLE_TIME, "letting the pour settle")
    if ids.size:
        left = inside(world, ids, name).sum()
        out = spilled(world, ids).sum() - before
        poured = ids.size - left - before
        if poured > 0 and out > SPILL_FRACTION * poured:
            raise PrimitiveError("spilled", f"{out} of {poured} poured particles missed {cup}")

"""Scooping in physics: take a spoonful out of a stock container with the held spoon.

The spoon comes over the container's opening with its bowl tipped :data:`SCOOP_PITCH` tip-down
(so its handle clears the rim while the bowl is below it) on the near side of the opening,
plunges :data:`PLUNGE_DEPTH` below the rim into the loose top of
the stock, sweeps toward the far side, comes up, and levels out (up to
:data:`SWEEP_SIDES` sweeps while the robot sees fewer than :data:`MIN_SPOONFUL` particles in
its bowl). An opening too small for the bowl to sweep through (a
can's top, a bottle's neck, a carton's slot) is only dipped into, as far as the top: the
bowl comes up with what it finds there. What the bowl brings up is up to the particles.

The scoop abstraction (the pin welds of :mod:`skillkg_env.sim.world.welds`): at the moment the
bowl leaves the container (its floor rises past the container's top), every stock particle
lying inside the bowl's cavity is *pinned* to the spoon with its pre-declared inactive weld
(``<spoon>_pin_<particle>``), at its current relative pose, so a spoonful does not roll off
while the arm carries it (the real powder's cohesion). Particles heaped above the bowl's rim
are not pinned and stay or fall by physics. The pins are triggered by the geometric state
alone and released when the spoon is tipped over the cup
(:func:`~skillkg_env.sim.world.welds.release_pins`), after which the particles fall by physics.
A scoop whose bowl holds no particle at all as it leaves the container fails as
``nothing_scooped``: the robot sees its bowl empty.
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
from skillkg_env.sim.world.packages import opening_width
from skillkg_env.sim.world.queries import all_particles, cavity_of
from skillkg_env.sim.world.welds import engage_weld, pin_weld_ids

SCOOP_PITCH = math.radians(30)  # rad, bowl tip-down while in the container
PLUNGE_DEPTH = 0.014  # m, bowl bottom (at its centre) below the container's rim while sweeping
PLUG_CLEARANCE = 0.001  # m, the bowl's tip above a stock's solid plug
HANDLE_CLEARANCE = 0.003  # m, handle above the rim where it crosses it
WALL_CLEARANCE = 0.003  # m, bowl tip short of the far wall
RIM_OVERHANG = 0.003  # m, the handle's margin beyond a container's outer wall (or its rim)
DIP_CLEARANCE = 0.002  # m, the bowl's floor above the top of an opening too small to sweep
ABOVE = 0.03  # m, bowl bottom above the rim before plunging and after levelling
DWELL = 0.2  # s, the bowl rests at the end of a sweep before the robot looks into it
SWEEP_SIDES = (0.0,) * 5  # m, line of each successive sweep (while too little came up)
MIN_SPOONFUL = 3  # particles the robot wants to see in the bowl
HEAP_DIAMETERS = 1.5  # particles this many diameters above the rim count as seen in the bowl
PIN_SLACK = 0.003  # m, tolerance of "inside the bowl" for pinning
WATCH_EVERY = 5  # physics steps between looks at whether the bowl has left the container
SCOOP_VELOCITY = np.full(6, 0.25)  # rad/s, in the stock (sweeping, and lifting out of it)
#: The bowl draws back from the far wall as it rises out of the stock, this far (m) per metre
#: risen: rising straight up, its tip (3 mm from the wall) dragged particles up the wall and
#: over the rim. At 1 (45 deg) the tip leaves the wall as fast as it rises and the handle,
#: pitched 30 deg, still rises 1 - tan(30 deg) = 0.42 m per metre where it crosses the near rim.
RISE_DRAWBACK = 1.0

#: A lift out of the stock: the joint paths of the bowl rising out of it, then levelling.
Lift = tuple[np.ndarray, np.ndarray]


def _opening(world: World, container: str) -> tuple[float, float]:
    """The radii (m) the bowl may sweep inside and where the handle crosses the top.

    An open top's inside and its outer wall (or rim); a hole's edge for both.
    """
    obj = world.objects[container]
    outer = obj.size[0] / 2
    if obj.container is None or obj.container.opening >= 1:
        rim = obj.container.rim if obj.container is not None else 0.0
        return outer - WALL, outer + max(rim, RIM_OVERHANG)
    hole = opening_width(obj.container, obj.size) / 2
    return hole, hole


def scoop_poses(
    world: World, spoon: str, container: str, heading: float, side: float = 0.0
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Spoon poses (origin = bowl bottom centre, rotation): above, down, swept, up, level.

    The bowl sweeps along ``heading`` (from the gripper's side to the far wall) as far as the
    handle clears the near rim and the tip the far wall, ``side`` (m) to the left of the axis.
    When the opening is too small for that, the bowl is only lowered onto it (to
    :data:`DIP_CLEARANCE` above the top, over its centre): down and swept are the same pose.
    """
    obj = world.objects[container]
    r_in, r_out = _opening(world, container)
    half, _ = spoon_bowl(world.objects[spoon].size[1])
    sin, cos = math.sin(SCOOP_PITCH), math.cos(SCOOP_PITCH)
    depth = PLUNGE_DEPTH
    floor = world.stock_floor.get(container)
    if floor is not None:  # the bowl's tip stays clear of the stock's solid plug
        depth = min(depth, obj.size[2] - floor - PLUG_CLEARANCE - half * sin)
    start = (depth + HANDLE_CLEARANCE) / sin - r_out
    end = r_in - WALL_CLEARANCE - half * cos
    if start >= end:  # no room to sweep: the bowl comes down onto the opening and back
        start = end = 0.0
        depth = -DIP_CLEARANCE - half * sin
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
        (top + u * (end - RISE_DRAWBACK * ABOVE / 2) + np.array([0.0, 0.0, ABOVE / 2]), tipped),
        (top + u * (end - RISE_DRAWBACK * ABOVE / 2) + np.array([0.0, 0.0, ABOVE]), level),
    ]


def scoop(robot: Robot, container: str, spoon: str) -> int:
    """Scoop a spoonful out of ``container`` with the held ``spoon``.

    Returns:
        The particles in the bowl as it left the container (the stock's are pinned).

    Raises:
        PrimitiveError: ``not_holding`` (the spoon is not in the gripper),
            ``nothing_scooped`` (the bowl came out empty) and the motion reasons.
    """
    world = robot.world
    robot.expect_holding(spoon)
    if container == spoon:
        raise PrimitiveError("collision", f"{spoon} cannot scoop out of itself")
    offset = held_offset(world, spoon)
    position = world.perceived_position(container)
    radial = math.atan2(position[1], position[0])

    def plan(option: tuple[bool, float]) -> tuple[np.ndarray, list[np.ndarray], list[Lift]]:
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
        lift = _LiftWatch(world, spoon, container)
        rise, level = lifts[attempt]
        with robot.watching(lift):
            # as slow as the sweep while the bowl comes up through the stock: the powder it
            # pushes up resists with its inertia, at the planning speed (1.5 rad/s) a torque
            # on the handle beyond the grip's friction (a slip)
            robot.follow(
                rise,
                f"lifting {spoon} out of {container}",
                allowed=inside,
                velocity=SCOOP_VELOCITY,
                glide=True,
            )
        lift.leave()  # an arm that stopped short: the bowl's content as it is now
        robot.follow(level, f"levelling {spoon} over {container}", allowed=inside, glide=True)
    if lift.count == 0:
        raise PrimitiveError("nothing_scooped", f"nothing in {spoon}'s bowl as it left {container}")
    return lift.count


class _LiftWatch:
    """A step observer that pins the bowl's stock particles as the bowl leaves the container.

    The bowl has left once its floor (the spoon's origin) is above the container's top (its
    ``mouth`` site); at that step every stock particle inside the bowl is pinned
    (:func:`pin_scooped`) and :attr:`count` holds how many particles of any kind lay there.
    """

    def __init__(self, world: World, spoon: str, container: str) -> None:
        self.world, self.spoon, self.container = world, spoon, container
        self.count: int | None = None
        self._steps = 0

    def __call__(self, model, data) -> None:
        self._steps += 1
        if self.count is not None or self._steps % WATCH_EVERY:
            return
        world = self.world
        bowl = world.pose(self.spoon)[0]
        if bowl[2] > world.site(f"{self.container}/mouth")[2]:
            self.leave()

    def leave(self) -> None:
        """Pin what lies in the bowl now (once)."""
        if self.count is not None:
            return
        every = all_particles(self.world)
        inside = bowl_contents(self.world, self.spoon, every) if every.size else every
        self.count = int(np.count_nonzero(inside))
        pin_scooped(self.world, self.spoon)


def _sweeps(
    robot: Robot, spoon: str, container: str, heading: float, offset, fallback: bool
) -> tuple[np.ndarray, list[np.ndarray], list[Lift]]:
    """The carry over the container, then one joint path per sweep line and its lift.

    A lift is two joint paths: the bowl rising out of the stock, then levelling above it.

    Every sweep starts where the carry ends (over the first line), so going back up a sweep
    in reverse brings the arm there for the next one, on the same IK branch.
    """
    world = robot.world
    sweeps, lifts = [], []
    carry = None
    for side in SWEEP_SIDES:
        poses = scoop_poses(world, spoon, container, heading, side)
        dip = np.allclose(poses[1][0], poses[2][0])  # no room to sweep: one dip
        poses = [tcp_for(p, r, offset) for p, r in poses]
        if carry is None:
            carry = robot.paths.carry_path(
                *poses[0], f"bringing {spoon} over {container}", fallback=fallback
            )
            legs = poses[1:2] if dip else poses[1:3]
        else:
            legs = poses[0:3]
        sweep = robot.paths.pose_path(legs, f"scooping {container}", carry[-1])
        rise = robot.paths.pose_path(poses[3:4], f"lifting {spoon}", sweep[-1])
        lifts.append((rise, robot.paths.pose_path(poses[4:], f"levelling {spoon}", rise[-1])))
        sweeps.append(sweep)
        if dip:
            break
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
    """Pin every stock particle lying inside the bowl (not heaped above it) to the spoon.

    Returns:
        How many were pinned.
    """
    welds = pin_weld_ids(world.model, spoon)
    if not welds:
        return 0
    bodies = np.array(sorted(welds))
    inside = bodies[bowl_contents(world, spoon, bodies)]
    for body in inside:
        engage_weld(world.model, world.data, welds[int(body)])
    return len(inside)


def _heap(world: World, bodies: np.ndarray) -> float:
    """How high a spoonful of these particles may heap above the bowl, m (0 for none)."""
    if bodies.size == 0:
        return 0.0
    radius = float(np.max(world.model.geom_size[world.model.body_geomadr[bodies], 0]))
    return HEAP_DIAMETERS * 2 * radius

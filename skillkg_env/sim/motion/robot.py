"""The robot in a world, moved in physics: IK -> planning -> tracking, the grasp abstraction.

:class:`Robot` moves the arm only through its actuators
(:func:`~skillkg_env.sim.robot.control.track` and :func:`~skillkg_env.sim.robot.control.hold`
step the simulation); nothing is teleported. Paths come from its
:class:`~skillkg_env.sim.motion.paths.PathPlanner`. Every motion ends in a
:class:`~skillkg_env.sim.motion.errors.PrimitiveError` when it cannot be done: no IK solution
(``ik_unreachable``), no collision-free path (``plan_failed``), an unexpected contact of the arm
or what it holds with another object (``collision``), a tracking that does not settle
(``timeout``), a diverging simulation (``unstable``).

The grasp abstraction (see :func:`skillkg_env.sim.world.welds.engage_grasp_weld`): once the
closed fingers touch the object with both pads, each over a real contact patch of at least
:data:`~skillkg_env.sim.world.welds.MIN_PATCH_AREA`, the object is welded to the gripper at its
current relative pose (friction alone lets it slip about 2 mm/s); :meth:`Robot.release` frees
it. The weld is limited by what the pads could hold by friction
(:class:`~skillkg_env.sim.world.welds.GraspLimit`: the friction coefficient times the pads'
normal forces, over their contact patches): every :data:`SLIP_CHECK_EVERY` steps the wrench
the grasp transmits is read from the constraint forces, and a load beyond the limit for
:data:`SLIP_CHECKS` checks in a row breaks the weld: the object slips (``dropped``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager

import mujoco
import numpy as np

from skillkg_env.sim.motion.contacts import NOTHING, Allowed, ContactGuard
from skillkg_env.sim.motion.errors import PrimitiveError
from skillkg_env.sim.motion.grasp import grasp_load, measure_grasp
from skillkg_env.sim.motion.paths import PathPlanner
from skillkg_env.sim.naming import GRIPPER_PREFIX
from skillkg_env.sim.robot.control import TrackResult, hold, track
from skillkg_env.sim.robot.ik import IKSolver
from skillkg_env.sim.robot.model import GRIPPER_OPEN, GRIPPER_SQUEEZE, PAD_GEOMS
from skillkg_env.sim.robot.planning import CollisionChecker, PlannerConfig
from skillkg_env.sim.robot.trajectory import time_parameterize
from skillkg_env.sim.world import queries
from skillkg_env.sim.world.build import World
from skillkg_env.sim.world.welds import (
    MIN_PATCH_AREA,
    GraspLimit,
    engage_grasp_weld,
    release_grasp_weld,
)

SLOW_VELOCITY = np.full(6, 0.4)  # rad/s, joint speed limit of guarded Cartesian moves
SLOW_ACCELERATION = np.full(6, 2.0)  # rad/s^2
CARRY_VELOCITY = np.full(6, 1.2)  # rad/s, joint speed limit of carrying moves
HELD_TOLERANCE = 0.012  # rad, settle tolerance while carrying (payloads sag a few mrad)
FREE_TOLERANCE = 0.006  # rad, settle tolerance with an empty hand
GRIPPER_CLOSE_TIME = 0.7  # s, closing the fingers fully (75 mm/s each)
GRIPPER_OPEN_TIME = 0.4  # s
CONTACT_CHECK_EVERY = 5  # physics steps between checks for forbidden contacts
SLIP_CHECK_EVERY = 5  # physics steps between checks of the grasp's load against its limit
# checks in a row over the limit for a grasp to slip: a load sustained over them (20 ms)
# slips it, the millisecond spike of an impact (which moves the object micrometres) does not
SLIP_CHECKS = 3

StepObserver = Callable[[mujoco.MjModel, mujoco.MjData], None]


class Robot:
    """The UR5 + gripper of a world, moved in physics.

    Args:
        world: The world (its data is advanced in place).
        observers: Called after every physics step (a video recorder, the goal trace).
        planner: Planner settings.
    """

    def __init__(
        self,
        world: World,
        observers: Iterable[StepObserver] = (),
        planner: PlannerConfig | None = None,
    ) -> None:
        self.world = world
        self.model, self.data, self.index = world.model, world.data, world.index
        self.ik = IKSolver(self.model, self.index)
        self.observers = list(observers)
        self.paths = PathPlanner(self, planner)
        self.held: str | None = None
        self.memory: dict[str, np.ndarray] = {}  # where each picked object came from (x, y)
        self._pads = np.array([self.model.geom(GRIPPER_PREFIX + p).id for p in PAD_GEOMS])
        self._guard = ContactGuard(world)
        self._allowed: Allowed | None = None
        self._steps = 0
        self.contact: tuple[str, str] | None = None
        self.limit: GraspLimit | None = None  # what the current grasp can hold
        self.slip: tuple[str, float] | None = None  # (object, load) of a grasp that gave way
        self.peak_load: dict[str, float] = {}  # each held object's largest sustained load
        self._loads: list[float] = []  # the grasp's last loads (utilisations of its limit)

    # --------------------------------------------------------------- state
    @property
    def random_plans(self) -> int:
        """Joint plans so far that needed RRTConnect (see :class:`PathPlanner`)."""
        return self.paths.random_plans

    @property
    def q(self) -> np.ndarray:
        """Arm joint angles now, rad."""
        return self.index.arm_qpos(self.data)

    def tcp(self) -> tuple[np.ndarray, np.ndarray]:
        """The tcp's world position and rotation matrix now."""
        return self.index.tcp_pose(self.data)

    def tcp_quat(self) -> np.ndarray:
        """The tcp's world orientation (w, x, y, z) now."""
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, self.data.site_xmat[self.index.tcp_site_id])
        return quat

    @contextmanager
    def watching(self, observer: StepObserver) -> Iterator[None]:
        """Call ``observer`` after every physics step inside the block (as the observers)."""
        self.observers.append(observer)
        try:
            yield
        finally:
            self.observers.remove(observer)

    @contextmanager
    def robust_contacts(self) -> Iterator[None]:
        """Use MuJoCo's Newton solver inside the block (a tool pushing through particles).

        The world runs the faster conjugate-gradient solver (see
        :data:`skillkg_env.sim.world.build.SOLVER`); when a spoon or a tea bag is pressed into a
        packed bed of particles CG can diverge, Newton does not.
        """
        previous = self.model.opt.solver
        self.model.opt.solver = mujoco.mjtSolver.mjSOL_NEWTON
        try:
            yield
        finally:
            self.model.opt.solver = previous

    # ------------------------------------------------------------ stepping
    def _on_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> bool:
        for observer in self.observers:
            observer(model, data)
        self._steps += 1
        check_slip = self.held is not None and self.limit is not None
        if check_slip and self._steps % SLIP_CHECK_EVERY == 0 and self._slipped():
            return True
        if self._allowed is not None and self._steps % CONTACT_CHECK_EVERY == 0:
            self.contact = self._forbidden_contact()
            return self.contact is not None
        return False

    def _slipped(self) -> bool:
        """Check the grasp's load against its limit; break the weld if it is exceeded."""
        name = self.held
        self._loads = [
            *self._loads[1 - SLIP_CHECKS :],
            grasp_load(self.world, self._pads, name, self.limit),
        ]
        sustained = min(self._loads) if len(self._loads) == SLIP_CHECKS else 0.0
        self.peak_load[name] = max(self.peak_load.get(name, 0.0), sustained)
        if sustained <= 1.0:
            return False
        load = sustained
        release_grasp_weld(self.model, self.data, name)
        self.held, self.limit, self.slip = None, None, (name, load)
        return True

    def _forbidden_contact(self) -> tuple[str, str] | None:
        """The first contact the current motion may not make: (mover, object), or None."""
        return self._guard.forbidden(self.data, self._allowed, self.held)

    def _result(self, result: TrackResult, what: str) -> None:
        if result.status == "unstable":
            raise PrimitiveError("unstable", f"the simulation diverged while {what}")
        if self.slip is not None:
            name, load = self.slip
            self.slip = None
            raise PrimitiveError(
                "dropped",
                f"{name} slipped out of the grasp while {what} (the load was {load:.2f} times "
                "what the pads hold by friction)",
            )
        if result.status == "stopped" and self.contact is not None:
            mover, other = self.contact
            raise PrimitiveError("collision", f"{mover} hit {other} while {what}")
        if result.status == "timeout":
            raise PrimitiveError("timeout", f"the arm did not settle while {what}")

    def wait(self, duration: float, what: str = "waiting", allowed: Allowed | None = None) -> None:
        """Step ``duration`` s with the current controls."""
        self._allowed = allowed
        try:
            self._result(hold(self.model, self.data, duration, step_callback=self._on_step), what)
        finally:
            self._allowed = None

    def follow(
        self,
        path: np.ndarray,
        what: str,
        *,
        allowed: Allowed | None = NOTHING,
        velocity: np.ndarray | None = None,
        acceleration: np.ndarray | None = None,
        glide: bool = False,
    ) -> None:
        """Track joint waypoints (``glide``: through them without stopping) in physics."""
        kwargs = {}
        if velocity is not None:
            kwargs["max_velocity"] = velocity
        if acceleration is not None:
            kwargs["max_acceleration"] = acceleration
        trajectory = time_parameterize(path, stop_at_waypoints=not glide, **kwargs)
        tolerance = HELD_TOLERANCE if self.held else FREE_TOLERANCE
        self._allowed = allowed
        try:
            result = track(
                self.model,
                self.data,
                trajectory,
                index=self.index,
                tolerance=tolerance,
                step_callback=self._on_step,
            )
        finally:
            self._allowed = None
        self._result(result, what)

    # ------------------------------------------------------------ planning

    def move_to(
        self,
        pos: np.ndarray,
        quat: np.ndarray,
        what: str,
        *,
        ignore: Sequence[str] = (),
        may_touch: Sequence[str] = (),
        allowed: Allowed | None = NOTHING,
    ) -> None:
        """Plan a collision-free joint motion to a tcp pose and track it."""
        checker = self.paths.checker(self.paths.transit_config(ignore, may_touch))
        goal = self.paths.solve(pos, quat, what, checker)
        self.move_joints(goal, what, checker, allowed=allowed)

    def move_joints(
        self,
        goal: np.ndarray,
        what: str,
        checker: CollisionChecker | None = None,
        *,
        allowed: Allowed | None = NOTHING,
    ) -> None:
        """Move the arm to ``goal`` along a collision-free joint path (:meth:`PathPlanner.plan`)."""
        self.follow(self.paths.plan(goal, what, checker), what, allowed=allowed)

    def carry_to(self, pos: np.ndarray, quat: np.ndarray, what: str) -> None:
        """Carry the held object upright to a tcp pose (:meth:`PathPlanner.carry_path`).

        When no upright path exists, plan a free joint motion instead.
        """
        try:
            path = self.paths.carry_path(pos, quat, what)
        except PrimitiveError:
            self.move_to(pos, quat, what)
            return
        self.follow(path, what, velocity=CARRY_VELOCITY, glide=True)

    def move_line(
        self,
        pos: np.ndarray,
        quat: np.ndarray | None,
        what: str,
        *,
        allowed: Allowed | None = NOTHING,
        velocity: np.ndarray = SLOW_VELOCITY,
        step: float = 0.01,
    ) -> None:
        """Move the tcp in a straight line (and slerp) to a pose, slowly, in physics."""
        line = self.ik.linear_path(self.q, pos, quat, data=self.data, step=step)
        if not line.success:
            raise PrimitiveError("ik_unreachable", f"{what}: {line.message}")
        self.follow(
            line.path,
            what,
            allowed=allowed,
            velocity=velocity,
            acceleration=SLOW_ACCELERATION,
            glide=True,
        )

    def move_poses(
        self,
        poses: Sequence[tuple[np.ndarray, np.ndarray]],
        what: str,
        *,
        allowed: Allowed | None = NOTHING,
        velocity: np.ndarray = SLOW_VELOCITY,
        acceleration: np.ndarray = SLOW_ACCELERATION,
    ) -> None:
        """Glide through a dense sequence of tcp poses (each solved from the previous one)."""
        self.follow(
            self.paths.pose_path(poses, what),
            what,
            allowed=allowed,
            velocity=velocity,
            acceleration=acceleration,
            glide=True,
        )

    # -------------------------------------------------------------- gripper
    def close_gripper(self, what: str, allowed: Allowed | None = None) -> None:
        """Close the fingers and squeeze (they stop on whatever is between them)."""
        self.data.ctrl[self.index.gripper_actuator_id] = GRIPPER_SQUEEZE
        self.wait(GRIPPER_CLOSE_TIME, what, allowed)

    def open_gripper(self, what: str, allowed: Allowed | None = None) -> None:
        """Open the fingers fully."""
        self.data.ctrl[self.index.gripper_actuator_id] = GRIPPER_OPEN
        self.wait(GRIPPER_OPEN_TIME, what, allowed)

    def pads_touching(self, name: str) -> tuple[bool, bool]:
        """Whether the left and right pads touch object ``name`` now."""
        data = self.data
        n = data.ncon
        g1, g2 = data.contact.geom1[:n], data.contact.geom2[:n]
        bodies = self.model.geom_bodyid
        root = self.model.body_rootid
        target = self.world.body(name)
        touching = []
        for pad in self._pads:
            other = np.where(g1 == pad, g2, np.where(g2 == pad, g1, -1))
            other = other[other >= 0]
            touching.append(bool(np.any(root[bodies[other]] == target)))
        return touching[0], touching[1]

    def grasp(self, name: str) -> None:
        """Close on object ``name`` and weld it, if the pads hold it (the grasp abstraction).

        Both pads must touch the object, each over a contact patch of at least
        :data:`~skillkg_env.sim.world.welds.MIN_PATCH_AREA`; the weld then holds what the
        pads' friction could (:attr:`limit`).

        Raises:
            PrimitiveError: ``grasp_failed`` when a pad does not touch the object, or touches
                it too little.
        """
        self.close_gripper(f"closing on {name}", Allowed(touch=(name,)))
        left, right = self.pads_touching(name)
        if not (left and right):
            self.open_gripper(f"opening after missing {name}")
            raise PrimitiveError(
                "grasp_failed",
                f"{name}: left pad {'on' if left else 'off'}, right pad "
                f"{'on' if right else 'off'} the object",
            )
        limit = measure_grasp(self.world, self._pads, name)
        small = [p.area for p in limit.patches if p.area < MIN_PATCH_AREA]
        if small:
            self.open_gripper(f"opening after barely touching {name}")
            raise PrimitiveError(
                "grasp_failed",
                f"{name}: a pad touches it over {1e6 * min(small):.0f} mm^2, less than the "
                f"{1e6 * MIN_PATCH_AREA:.0f} mm^2 a grasp needs",
            )
        engage_grasp_weld(self.model, self.data, name)
        self.held, self.limit, self._loads = name, limit, []

    def release(self) -> str:
        """Unweld the held object and open the fingers; returns the object's name."""
        if self.held is None:
            raise PrimitiveError("not_holding", "nothing to release")
        name = self.held
        release_grasp_weld(self.model, self.data, name)
        self.held, self.limit = None, None
        self.open_gripper(f"releasing {name}", Allowed(touch=(name,)))
        return name

    def holding(self) -> str | None:
        """The object welded to the gripper (read from the weld state), if any."""
        welded = queries.held(self.world)
        return welded[0] if welded else None

    def expect_holding(self, name: str) -> None:
        """Check that object ``name`` is in the gripper before a primitive uses it.

        Raises:
            PrimitiveError: ``not_holding`` otherwise.
        """
        holding = self.holding()
        if holding != name:
            raise PrimitiveError(
                "not_holding", f"{name} is not in the gripper ({holding or 'nothing'} is)"
            )

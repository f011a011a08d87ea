"""Paths for the robot's motions in a world: collision checking, IK, joint planning, lines.

:class:`PathPlanner` computes joint waypoints and never steps the simulation (the
:class:`~skillkg_env.sim.motion.robot.Robot` tracks them). Joint plans try deterministic
strategies first (the straight segment, detours through raised or wrist-first poses), so that
an execution depends on its seed only; RRTConnect (OMPL, one random generator per process) is
the last resort and is counted in :attr:`PathPlanner.random_plans`. Carrying paths keep a held
container upright: up to :data:`CARRY_HEIGHT`, across, down.

The planner reads the arm it plans for through the small :class:`Arm` protocol (the world, the
IK solver, what is held), which the robot satisfies; it never imports the robot.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from itertools import pairwise
from typing import Protocol

import mujoco
import numpy as np

from skillkg_env.sim.frames import mat_of, quat_of
from skillkg_env.sim.motion.errors import PrimitiveError
from skillkg_env.sim.robot.ik import IKSolver
from skillkg_env.sim.robot.model import HOME_QPOS
from skillkg_env.sim.robot.planning import (
    CheckerConfig,
    CollisionChecker,
    JointPlanner,
    PlannerConfig,
)
from skillkg_env.sim.world.build import World
from skillkg_env.sim.world.queries import contents

DETOUR_HEIGHTS = (0.15, 0.3)  # m, tcp lifts of the deterministic detours tried before RRT
CARRY_HEIGHT = 1.05  # m, tcp height (world) of upright carrying moves
CARRY_TILT = np.radians(15)  # rad, a carried object may tilt this much on a planned detour
# IK seeds when re-solving a goal to replan to: the current angles, with the wrist flipped.
WRIST_FLIPS = tuple(
    np.array(f)
    for f in (
        [0, 0, 0, 0, 0, 0],
        [0, 0, 0, 0, np.pi, 0],
        [0, 0, 0, 0, -np.pi, 0],
        [0, 0, 0, np.pi, 0, 0],
        [0, 0, 0, -np.pi, 0, 0],
    )
)


class Arm(Protocol):
    """What the planner reads of the arm it plans for (the robot provides it).

    Attributes:
        world: The world the arm is in (its state is only read).
        ik: The arm's IK solver.
        held: The object in the gripper, if any.
    """

    world: World
    ik: IKSolver
    held: str | None


class PathPlanner:
    """Joint paths for one arm (see the module docstring).

    Args:
        arm: The arm whose world, state and IK solver are used (only read).
        config: Settings of the RRTConnect fallback.
    """

    def __init__(self, arm: Arm, config: PlannerConfig | None = None) -> None:
        self.arm = arm
        self.world = arm.world
        self.config = config or PlannerConfig(timeout=1.0)
        self.plans = 0  # joint plans made
        self.random_plans = 0  # of which needed RRTConnect (not reproducible across a process)
        self._checkers: dict[CheckerConfig, CollisionChecker] = {}
        self._fk_data = mujoco.MjData(self.world.model)

    def q(self) -> np.ndarray:
        """The arm's joint angles now, rad."""
        return self.world.index.arm_qpos(self.world.data)

    def checker(self, config: CheckerConfig) -> CollisionChecker:
        """A collision checker for ``config``, synchronised with the current state."""
        checker = self._checkers.get(config)
        if checker is None:
            checker = self._checkers[config] = CollisionChecker(
                self.world.model, self.world.data, config, self.world.index
            )
        else:
            checker.sync(self.world.data)
        return checker

    def transit_config(self, ignore: Sequence[str] = (), may_touch: Sequence[str] = ()):
        """The checker settings of a free-space motion (with what is held, if anything)."""
        return CheckerConfig(
            ignore_bodies=tuple(f"{n}/" for n in ignore),
            attached_body=f"{self.arm.held}/" if self.arm.held else None,
            attached_may_touch=tuple(may_touch),
        )

    def solve(
        self,
        pos: np.ndarray,
        quat: np.ndarray,
        what: str,
        checker: CollisionChecker | None = None,
        seed: np.ndarray | None = None,
    ) -> np.ndarray:
        """IK for a tcp pose (collision-free under ``checker``), nearest the current angles."""
        result = self.arm.ik.solve(
            pos,
            quat,
            seed=self.q() if seed is None else seed,
            data=self.world.data,
            is_valid=checker.is_valid if checker is not None else None,
        )
        if not result.success:
            raise PrimitiveError("ik_unreachable", f"{what}: {result.message}")
        return result.qpos

    def plan(
        self,
        goal: np.ndarray,
        what: str,
        checker: CollisionChecker | None = None,
        start: np.ndarray | None = None,
        allow_random: bool = True,
    ) -> np.ndarray:
        """A collision-free joint path from the current angles to ``goal``.

        Deterministic strategies first, so an execution depends on its seed only: the straight
        joint segment, then detours through the start or the goal raised by
        :data:`DETOUR_HEIGHTS` (tcp straight up). Only then OMPL's RRTConnect, whose result
        depends on its process-wide random generator.

        Raises:
            PrimitiveError: ``collision`` when the arm starts in collision, ``plan_failed``
                when no path is found.
        """
        checker = checker or self.checker(self.transit_config())
        planner = JointPlanner(checker, self.config)
        start = self.q() if start is None else np.asarray(start, dtype=float)
        goal = np.asarray(goal, dtype=float)
        self.plans += 1
        if not checker.is_valid(start):
            raise PrimitiveError("collision", f"{what}: the arm starts in collision")
        if not checker.is_valid(goal):
            raise PrimitiveError("plan_failed", f"{what}: the goal is in collision")
        if planner.motion_valid(start, goal):
            return np.array([start, goal])
        for height in DETOUR_HEIGHTS:
            for via in self._detours(start, goal, height, checker):
                path = np.array([start, *via, goal])
                if all(planner.motion_valid(a, b) for a, b in pairwise(path)):
                    return path
        if not allow_random:
            raise PrimitiveError("plan_failed", f"{what}: no deterministic path")
        plan = planner.plan(start, goal)
        self.random_plans += 1
        if not plan.success:
            raise PrimitiveError("plan_failed", f"{what}: {plan.status}")
        return plan.path

    def _detours(
        self, start: np.ndarray, goal: np.ndarray, height: float, checker: CollisionChecker
    ) -> list[list[np.ndarray]]:
        """Via points: the start raised, the goal raised, both (tcp straight up)."""
        raised = []
        for q in (start, goal):
            pos, quat = self.fk(q)
            result = self.arm.ik.solve(
                pos + np.array([0.0, 0.0, height]),
                quat,
                seed=q,
                data=self.world.data,
                restarts=2,
                is_valid=checker.is_valid,
            )
            raised.append(result.qpos if result.success else None)
        up_start, up_goal = raised
        options = []
        if up_start is not None and up_goal is not None:
            options.append([up_start, up_goal])
        options += [[q] for q in (up_start, up_goal) if q is not None]
        # The wrist first, then the arm; or the arm first, then the wrist.
        wrist_first = np.concatenate([start[:3], goal[3:]])
        arm_first = np.concatenate([goal[:3], start[3:]])
        options += [[wrist_first], [arm_first]]
        if up_start is not None:
            options.append([up_start, np.concatenate([up_start[:3], goal[3:]])])
        return options

    def carry_path(
        self,
        pos: np.ndarray,
        quat: np.ndarray,
        what: str,
        checker: CollisionChecker | None = None,
        start: np.ndarray | None = None,
        fallback: bool = True,
    ) -> np.ndarray:
        """Joint waypoints that carry the held object upright: up, across, down (tcp lines).

        The tcp rises to :data:`CARRY_HEIGHT`, moves straight over the goal (turning about the
        vertical only), and comes down; an open container keeps its content. When the arm's
        current branch cannot do that without a collision, it goes up, then takes a planned
        joint motion to the goal raised (solved afresh; only if ``fallback``), then comes down.
        Raises like :meth:`pose_path`.
        """
        checker = checker or self.checker(self.transit_config())
        q0 = self.q() if start is None else np.asarray(start, dtype=float)
        p0, _ = self.fk(q0)
        height = max(CARRY_HEIGHT, p0[2], pos[2])
        up = np.array([p0[0], p0[1], height])
        over = np.array([pos[0], pos[1], height])
        goal = np.asarray(pos, dtype=float)
        try:
            return self._lines(q0, [(up, None), (over, quat), (goal, quat)], what, checker)
        except PrimitiveError as first:
            if not fallback:
                raise
            try:
                rise = self._lines(q0, [(up, None)], what, checker)
                path = self._replanned(rise, over, goal, quat, what, checker)
            except PrimitiveError:
                raise first from None
            if not self._keeps_upright(path):
                raise first
            return path

    def _replanned(
        self,
        rise: np.ndarray,
        over: np.ndarray,
        goal: np.ndarray,
        quat: np.ndarray,
        what: str,
        checker: CollisionChecker,
    ) -> np.ndarray:
        """From the raised start, a joint motion to the goal raised, then down to the goal.

        The goal raised is solved from several seeds (the current angles, then the IK's
        fixed restarts) and the first solution a deterministic path reaches wins; RRTConnect
        only when none does.
        """
        candidates = []
        seeds = [rise[-1] + flip for flip in WRIST_FLIPS] + [HOME_QPOS]
        for seed in seeds:
            result = self.arm.ik.solve(
                over, quat, seed=seed, data=self.world.data, restarts=0, is_valid=checker.is_valid
            )
            if result.success and not any(
                np.allclose(result.qpos, c, atol=1e-3) for c in candidates
            ):
                candidates.append(result.qpos)
        if not candidates:
            raise PrimitiveError("ik_unreachable", f"{what}: no pose over the goal")
        for allow_random in (False, True):
            for raised in candidates:
                try:
                    joints = self.plan(raised, what, checker, rise[-1], allow_random)
                    down = self._lines(raised, [(goal, quat)], what, checker)
                except PrimitiveError:
                    continue
                return np.concatenate([rise, joints[1:], down[1:]])
        raise PrimitiveError("plan_failed", f"{what}: no path over the goal")

    def _keeps_upright(self, path: np.ndarray) -> bool:
        """Whether the held object stays within :data:`CARRY_TILT` of how it started.

        Only a held container with loose content (particles inside it) must stay upright.
        """
        held = self.arm.held
        if held is None or not self._has_content(held):
            return True
        _, tcp_rot = self.world.index.tcp_pose(self.world.data)
        _, obj_rot = self.world.pose(held)
        rel = tcp_rot.T @ obj_rot
        up0 = obj_rot[:, 2]
        for a, b in pairwise(path):
            steps = max(1, int(np.ceil(np.max(np.abs(b - a)) / 0.05)))
            for t in np.linspace(0.0, 1.0, steps + 1)[1:]:
                _, quat = self.fk(a + t * (b - a))
                up = (mat_of(quat) @ rel)[:, 2]
                if np.dot(up, up0) < np.cos(CARRY_TILT):
                    return False
        return True

    def _has_content(self, name: str) -> bool:
        """Whether loose particles (not pinned to a spoon) lie in object ``name`` now."""
        model, data = self.world.model, self.world.data
        pinned = {int(model.eq_obj2id[e]) for e in range(model.neq) if data.eq_active[e]}
        return any(int(b) not in pinned for b in contents(self.world, name))

    def _lines(
        self,
        start: np.ndarray,
        legs: Sequence[tuple[np.ndarray, np.ndarray | None]],
        what: str,
        checker: CollisionChecker,
    ) -> np.ndarray:
        return self._chain(start, legs, what, checker.is_valid, 0.02, "leg")

    def _chain(
        self,
        start: np.ndarray,
        targets: Sequence[tuple[np.ndarray, np.ndarray | None]],
        what: str,
        is_valid: Callable[[np.ndarray], bool] | None,
        step: float,
        label: str,
    ) -> np.ndarray:
        """Joint waypoints through tcp straight lines to each target pose in turn.

        Raises:
            PrimitiveError: ``ik_unreachable`` (a pose cannot be reached on the branch) or
                ``plan_failed`` (a waypoint fails ``is_valid``).
        """
        path = [np.asarray(start, dtype=float)]
        for k, (pos, quat) in enumerate(targets):
            line = self.arm.ik.linear_path(
                path[-1], pos, quat, data=self.world.data, step=step, is_valid=is_valid
            )
            if not line.success:
                reason = "plan_failed" if line.message.endswith("invalid") else "ik_unreachable"
                raise PrimitiveError(reason, f"{what}: {label} {k}: {line.message}")
            path.extend(line.path[1:])
        return np.array(path)

    def pose_path(
        self,
        poses: Sequence[tuple[np.ndarray, np.ndarray]],
        what: str,
        start: np.ndarray | None = None,
        checker: CollisionChecker | None = None,
    ) -> np.ndarray:
        """Joint waypoints through a dense sequence of tcp poses (each solved from the last).

        Raises:
            PrimitiveError: ``ik_unreachable`` (a pose cannot be reached on the branch) or
                ``plan_failed`` (a waypoint collides under ``checker``).
        """
        start = self.q() if start is None else start
        is_valid = checker.is_valid if checker is not None else None
        return self._chain(start, poses, what, is_valid, 0.01, "pose")

    def fk(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The tcp pose (position, quaternion) at arm angles ``q`` (on a scratch copy)."""
        scratch, index = self._fk_data, self.world.index
        scratch.qpos[:] = self.world.data.qpos
        scratch.qpos[index.qpos_adr] = q
        mujoco.mj_kinematics(self.world.model, scratch)
        site = index.tcp_site_id
        return scratch.site_xpos[site].copy(), quat_of(scratch.site_xmat[site])

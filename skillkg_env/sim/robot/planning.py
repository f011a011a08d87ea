"""Collision-free joint-space planning with OMPL's RRTConnect.

:class:`CollisionChecker` answers "is this arm configuration free?" on a private copy of the
model in which every robot geom carries a safety margin; only contacts that involve the robot
(or an object it holds) count, particles and named bodies can be ignored, and the held object
is carried along with the gripper. :class:`JointPlanner` tries the straight joint-space segment
first, otherwise runs RRTConnect, shortcuts the path greedily and returns the waypoints;
:func:`~skillkg_env.sim.robot.trajectory.time_parameterize` then times the waypoints.

OMPL notes (see DESIGN.md): states come from ``space.allocState()``, ``setup()`` is never
called before the start and goal are set, only ``haveExactSolutionPath()`` counts as success,
and the motion-check resolution is given as a fraction of the space's extent.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Iterable
from dataclasses import dataclass

import mujoco
import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from skillkg_env.sim.naming import PARTICLE_TAG
from skillkg_env.sim.robot.model import RobotIndex, subtree

ou.setLogLevel(ou.LOG_WARN)

ROBOT_BIT = 2  # contype bit of robot (and held) geoms in the checker's copy
WORLD_BIT = 1  # contype bit of everything else in the copy


@dataclass(frozen=True)
class CheckerConfig:
    """What counts as a collision.

    Attributes:
        margin: Clearance demanded between the robot (or held object) and the rest, m.
        self_margin: Clearance demanded between robot links, m.
        ignore_particles: Skip contacts with particle bodies.
        ignore_bodies: Body names whose contacts never count (e.g. an object being grasped).
        attached_body: Name of a free body held by the gripper: it moves with the gripper,
            its contacts with the gripper are allowed and its contacts with the rest count.
        attached_may_touch: Bodies the held object may touch (e.g. ``("table",)`` while it is
            lifted off, or the surface it is placed on).
    """

    margin: float = 0.01
    self_margin: float = 0.0
    ignore_particles: bool = True
    ignore_bodies: tuple[str, ...] = ()
    attached_body: str | None = None
    attached_may_touch: tuple[str, ...] = ()


class CollisionChecker:
    """Validity of arm configurations in a snapshot of the scene (see :meth:`sync`).

    Args:
        model: The scene model (not modified: the checker works on a copy).
        data: The current state; the other bodies stay where they are here.
        config: Margins and exceptions.
        index: The robot index (built when omitted).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        config: CheckerConfig | None = None,
        index: RobotIndex | None = None,
    ) -> None:
        self.config = config or CheckerConfig()
        self.index = index or RobotIndex.from_model(model)
        self.model = copy.deepcopy(model)
        self.model.opt.enableflags &= ~int(mujoco.mjtEnableBit.mjENBL_SLEEP)
        self.data = mujoco.MjData(self.model)
        self.checks = 0
        self._attached = self._resolve_attached()
        self._configure_geoms()
        self.sync(data)

    def sync(self, data: mujoco.MjData) -> None:
        """Take the other bodies' poses (and the held object's grasp) from ``data``.

        The checker works on a snapshot: call this after objects have moved.
        """
        self.data.qpos[:] = data.qpos
        mujoco.mj_kinematics(self.model, self.data)
        self._relative = self._attached_relative_pose()

    def _body(self, name: str) -> int:
        body = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
        if body < 0:
            raise KeyError(f"collision checker: no body named {name!r} in the model")
        return body

    def _resolve_attached(self) -> int | None:
        name = self.config.attached_body
        if name is None:
            return None
        body = self._body(name)
        joint = self.model.body_jntadr[body]
        if joint < 0 or self.model.jnt_type[joint] != mujoco.mjtJoint.mjJNT_FREE:
            raise ValueError(f"attached body {name!r} must have a free joint")
        return body

    def _configure_geoms(self) -> None:
        m, cfg = self.model, self.config
        ignored = {self._body(n) for n in cfg.ignore_bodies}
        if cfg.ignore_particles:
            ignored |= {b for b in range(m.nbody) if PARTICLE_TAG in m.body(b).name}
        moving = set(self.index.body_ids)
        if self._attached is not None:
            moving |= set(subtree(m, self._attached))
        self._moving_bodies = frozenset(moving)
        self._held_bodies = frozenset(moving - self.index.body_ids)
        self._held_may_touch = frozenset(self._body(n) for n in cfg.attached_may_touch)
        for g in range(m.ngeom):
            body = int(m.geom_bodyid[g])
            collides = m.geom_contype[g] != 0 or m.geom_conaffinity[g] != 0
            if not collides or body in ignored:
                m.geom_contype[g] = m.geom_conaffinity[g] = 0
            elif body in moving:
                m.geom_contype[g], m.geom_conaffinity[g] = ROBOT_BIT, ROBOT_BIT | WORLD_BIT
                m.geom_margin[g] = max(cfg.margin, cfg.self_margin)
                m.geom_gap[g] = 0.0
            else:
                m.geom_contype[g], m.geom_conaffinity[g] = WORLD_BIT, 0
        # The broad and mid phases prune by per-body bits and margins, which the compiler
        # derived from the geoms: derive them again from the edited geoms, so that pairs no
        # geom can collide (particles, world against world) never reach the narrow phase.
        for body in moving:
            m.body_margin[body] = max(cfg.margin, cfg.self_margin)
        for body in range(m.nbody):
            geoms = slice(m.body_geomadr[body], m.body_geomadr[body] + m.body_geomnum[body])
            m.body_contype[body] = np.bitwise_or.reduce(m.geom_contype[geoms], initial=0)
            m.body_conaffinity[body] = np.bitwise_or.reduce(m.geom_conaffinity[geoms], initial=0)

    def _attached_relative_pose(self) -> tuple[np.ndarray, np.ndarray] | None:
        if self._attached is None:
            return None
        d, link = self.data, self.index.gripper_body_id
        r_link = d.xmat[link].reshape(3, 3)
        r_obj = d.xmat[self._attached].reshape(3, 3)
        return r_link.T @ (d.xpos[self._attached] - d.xpos[link]), r_link.T @ r_obj

    def _place_attached(self) -> None:
        if self._relative is None:
            return
        offset, rotation = self._relative
        d, link = self.data, self.index.gripper_body_id
        r_link = d.xmat[link].reshape(3, 3)
        adr = self.model.jnt_qposadr[self.model.body_jntadr[self._attached]]
        # The free joint sits at the body origin, so qpos is the body pose itself.
        d.qpos[adr : adr + 3] = d.xpos[link] + r_link @ offset
        mujoco.mju_mat2Quat(d.qpos[adr + 3 : adr + 7], (r_link @ rotation).ravel())
        mujoco.mj_kinematics(self.model, d)

    def contacts(self, q: np.ndarray) -> list[tuple[str, str, float]]:
        """The contacts that make ``q`` invalid: (geom 1, geom 2, distance m)."""
        return self._counted_contacts(q, first_only=False)

    def _counted_contacts(self, q: np.ndarray, first_only: bool) -> list[tuple[str, str, float]]:
        m, d = self.model, self.data
        d.qpos[self.index.qpos_adr] = q
        mujoco.mj_kinematics(m, d)
        self._place_attached()
        mujoco.mj_collision(m, d)
        self.checks += 1
        bad = []
        if d.ncon == 0:
            return bad
        contact = d.contact
        geom1, geom2, dist = contact.geom1.tolist(), contact.geom2.tolist(), contact.dist.tolist()
        bodies = m.geom_bodyid
        for g1, g2, distance in zip(geom1, geom2, dist, strict=True):
            if not self._counts(int(bodies[g1]), int(bodies[g2]), distance):
                continue
            bad.append((m.geom(g1).name, m.geom(g2).name, distance))
            if first_only:
                break
        return bad

    def _counts(self, b1: int, b2: int, dist: float) -> bool:
        """Whether a contact at distance ``dist`` (m) between two bodies is a collision."""
        held1, held2 = b1 in self._held_bodies, b2 in self._held_bodies
        if b1 in self._moving_bodies and b2 in self._moving_bodies:
            if held1 and held2:
                return False  # inside the held object
            if held1 != held2 and (b2 if held1 else b1) in self.index.gripper_body_ids:
                return False  # the grasp itself
            return dist < self.config.self_margin
        if dist >= self.config.margin:
            return False
        other = b2 if held1 else b1 if held2 else None
        return other is None or other not in self._held_may_touch

    def is_valid(self, q: np.ndarray) -> bool:
        """True when ``q`` is inside the joint limits and no counted contact exists."""
        limits = self.index.limits
        if not ((q >= limits[:, 0]) & (q <= limits[:, 1])).all():
            return False
        return not self._counted_contacts(q, first_only=True)


@dataclass(frozen=True)
class PlannerConfig:
    """Planner settings.

    Attributes:
        timeout: Planning time limit, s.
        resolution: Joint-space step (Euclidean norm) between checked states along a
            motion, rad. With the UR5's lever arms (about 1 m at the base and shoulder, less
            outward; about 1.55 m for the norm of all six) a step of 12.5 mrad moves no point of
            the arm more than about 19 mm, so a state between two checked ones lies within
            10 mm of one of them: within the default 10 mm margin, still collision-free.
        window: Half width of the planning box around zero, rad (joint limits and the start
            and goal always stay inside it).
        seed: Seed of OMPL's process-wide generator, applied once on first use (OMPL keeps
            one generator per process; plans are reproducible only in a fresh process).
    """

    timeout: float = 2.0
    resolution: float = 0.0125
    window: float = np.pi
    seed: int | None = None


@dataclass(frozen=True)
class PlanResult:
    """Outcome of a planning query.

    Attributes:
        success: True when a collision-free path joins start and goal exactly.
        path: Waypoints including start and goal, shape (n, 6), rad (empty on failure).
        status: ``"direct"``, ``"planned"``, ``"invalid_start"``, ``"invalid_goal"`` or
            ``"no_path"``.
        planning_time: Wall time spent, s.
        checks: Validity checks performed.
    """

    success: bool
    path: np.ndarray
    status: str
    planning_time: float
    checks: int


_SEEDED = False


class JointPlanner:
    """RRTConnect in the arm's joint space against a :class:`CollisionChecker`."""

    def __init__(self, checker: CollisionChecker, config: PlannerConfig | None = None) -> None:
        global _SEEDED
        self.checker = checker
        self.config = config or PlannerConfig()
        if self.config.seed is not None and not _SEEDED:
            ou.RNG.setSeed(self.config.seed)
            _SEEDED = True

    def _bounds(self, *qs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        limits = self.checker.index.limits
        w = self.config.window
        low = np.maximum(limits[:, 0], np.minimum(-w, np.min(qs, axis=0) - 0.1))
        high = np.minimum(limits[:, 1], np.maximum(w, np.max(qs, axis=0) + 0.1))
        return low, high

    def motion_valid(self, q0: np.ndarray, q1: np.ndarray) -> bool:
        """True when every state every ``resolution`` rad along the segment is valid."""
        steps = int(np.ceil(np.linalg.norm(q1 - q0) / self.config.resolution))
        states = q0 + np.outer(np.linspace(0, 1, steps + 1)[1:], q1 - q0)
        is_valid = self.checker.is_valid
        return all(is_valid(q) for q in states)

    def plan(self, start: np.ndarray, goal: np.ndarray) -> PlanResult:
        """A collision-free joint path from ``start`` to ``goal`` (both shape (6,), rad)."""
        t0 = time.perf_counter()
        checks0 = self.checker.checks
        start, goal = np.asarray(start, float), np.asarray(goal, float)

        def result(ok: bool, path: Iterable, status: str) -> PlanResult:
            arr = np.asarray(list(path), dtype=float).reshape(-1, 6)
            elapsed = time.perf_counter() - t0
            return PlanResult(ok, arr, status, elapsed, self.checker.checks - checks0)

        if not self.checker.is_valid(start):
            return result(False, [], "invalid_start")
        if not self.checker.is_valid(goal):
            return result(False, [], "invalid_goal")
        if self.motion_valid(start, goal):
            return result(True, [start, goal], "direct")
        path = self._rrt_connect(start, goal)
        if path is None:
            return result(False, [], "no_path")
        return result(True, self.shortcut(path), "planned")

    def _rrt_connect(self, start: np.ndarray, goal: np.ndarray) -> np.ndarray | None:
        space = ob.RealVectorStateSpace(6)
        low, high = self._bounds(start, goal)
        bounds = ob.RealVectorBounds(6)
        for j in range(6):
            bounds.setLow(j, float(low[j]))
            bounds.setHigh(j, float(high[j]))
        space.setBounds(bounds)
        setup = og.SimpleSetup(space)
        checker = self.checker
        setup.setStateValidityChecker(
            lambda s: checker.is_valid(np.array([s[j] for j in range(6)]))
        )
        info = setup.getSpaceInformation()
        info.setStateValidityCheckingResolution(self.config.resolution / space.getMaximumExtent())
        start_state, goal_state = space.allocState(), space.allocState()
        for j in range(6):
            start_state[j], goal_state[j] = float(start[j]), float(goal[j])
        setup.setStartAndGoalStates(start_state, goal_state)
        setup.setPlanner(og.RRTConnect(info))
        setup.solve(self.config.timeout)
        if not setup.haveExactSolutionPath():
            return None
        solution = setup.getSolutionPath()
        return np.array(
            [[solution.getState(i)[j] for j in range(6)] for i in range(solution.getStateCount())]
        )

    def shortcut(self, path: np.ndarray) -> np.ndarray:
        """Greedy, deterministic shortcutting of a valid path.

        From each kept waypoint, jump to the farthest later waypoint that a valid straight
        segment reaches.
        """
        kept = [0]
        while kept[-1] < len(path) - 1:
            i = kept[-1]
            for j in range(len(path) - 1, i, -1):
                if j == i + 1 or self.motion_valid(path[i], path[j]):
                    kept.append(j)
                    break
        return path[kept]

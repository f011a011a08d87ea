"""Inverse kinematics of the arm's ``tcp`` site.

A thin wrapper over :func:`dm_control.utils.inverse_kinematics.qpos_from_site_pose`: it
solves for the six arm joints only, on a private copy of the model (contacts and constraints
disabled: only kinematics matter) and of the state (the caller's data is never touched),
retries from random seeds, maps the answer into the joint limits, verifies the pose it
reached, and reports an unreachable target as a failed :class:`IKResult` instead of raising.
"""

from __future__ import annotations

import copy
import dataclasses
import logging
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
from dm_control import mujoco as dm_mujoco
from dm_control.mujoco import wrapper
from dm_control.utils import inverse_kinematics

from skillkg_env.sim.robot.model import HOME_QPOS, RobotIndex

POSITION_TOLERANCE = 1e-3  # m
ORIENTATION_TOLERANCE = 1e-2  # rad
SOLVER_TOLERANCE = 1e-9  # dm_control's err_norm (m + rad) to stop iterating
MAX_STEPS = 100  # iterations per attempt
LINEAR_STEP = 0.01  # m, tcp spacing of Cartesian path waypoints
MAX_JOINT_JUMP = 0.3  # rad, largest joint change allowed between Cartesian waypoints
_KINEMATICS_ONLY = int(mujoco.mjtDisableBit.mjDSBL_CONTACT) | int(
    mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
)


@dataclass(frozen=True)
class IKResult:
    """Outcome of an IK query.

    Attributes:
        success: True when the reached pose is within tolerance and the joints within limits
            (and, if a validity check was given, the configuration passes it).
        qpos: Arm joint angles, shape (6,), rad (the best attempt, even on failure).
        pos_err: Distance from the reached tcp position to the target, m.
        rot_err: Angle between the reached and the target orientation, rad (0 if none given).
        attempts: Number of seeds tried.
        message: Why it failed ("" on success).
    """

    success: bool
    qpos: np.ndarray
    pos_err: float
    rot_err: float
    attempts: int
    message: str = ""


def _quat_angle(q1: np.ndarray, q2: np.ndarray) -> float:
    """Rotation angle between two unit quaternions, rad."""
    dot = abs(float(np.dot(q1, q2)))
    return 2.0 * float(np.arccos(min(1.0, dot)))


def wrap_into_limits(q: np.ndarray, limits: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Shift each angle by multiples of 2π into its range, nearest ``reference``.

    Angles that cannot be brought into range are returned unchanged (the caller checks).
    """
    out = q.copy()
    for j, (lo, hi) in enumerate(limits):
        candidates = q[j] + 2 * np.pi * np.arange(-3, 4)
        inside = candidates[(candidates >= lo) & (candidates <= hi)]
        if inside.size:
            out[j] = inside[np.argmin(np.abs(inside - reference[j]))]
    return out


@dataclass(frozen=True)
class CartesianPath:
    """Joint waypoints that move the tcp along a straight line.

    Attributes:
        success: True when every intermediate pose was solved without a branch jump.
        path: Waypoints from the start configuration on, shape (n, 6), rad (the part solved
            so far on failure).
        message: Why it failed ("" on success).
    """

    success: bool
    path: np.ndarray
    message: str = ""


def slerp(q0: np.ndarray, q1: np.ndarray, t: float) -> np.ndarray:
    """Spherical interpolation between unit quaternions (w, x, y, z)."""
    dot = float(np.dot(q0, q1))
    if dot < 0.0:
        q1, dot = -q1, -dot
    if dot > 0.9995:
        out = q0 + t * (q1 - q0)
        return out / np.linalg.norm(out)
    theta = np.arccos(dot)
    return (np.sin((1 - t) * theta) * q0 + np.sin(t * theta) * q1) / np.sin(theta)


class IKSolver:
    """Arm IK on a private dm_control Physics that shares the caller's model.

    Args:
        model: A compiled scene (see :mod:`skillkg_env.sim.world.scene`).
        index: Its robot index (built when omitted).
    """

    def __init__(self, model: mujoco.MjModel, index: RobotIndex | None = None) -> None:
        self.index = index or RobotIndex.from_model(model)
        # IK needs kinematics only: a private model copy without contacts and constraints
        # spares dm_control's every-iteration mj_fwdPosition the collision of the whole scene.
        private = copy.deepcopy(model)
        private.opt.disableflags |= _KINEMATICS_ONLY
        self._physics = dm_mujoco.Physics.from_model(wrapper.MjModel(private))

    def solve(
        self,
        target_pos: np.ndarray,
        target_quat: np.ndarray | None = None,
        *,
        seed: np.ndarray | None = None,
        data: mujoco.MjData | None = None,
        restarts: int = 8,
        rng: np.random.Generator | None = None,
        is_valid: Callable[[np.ndarray], bool] | None = None,
    ) -> IKResult:
        """Joint angles that put the ``tcp`` site at a pose.

        Args:
            target_pos: World position, shape (3,), m.
            target_quat: World orientation (w, x, y, z), or None for position only.
            seed: First initial guess, shape (6,), rad (default: ``data``'s arm angles,
                else the home pose).
            data: The current state; only read (for the seed and the other joints).
            restarts: Additional random seeds to try after the first fails.
            rng: Source of the random seeds (default: a fixed-seed generator, so the same
                query gives the same answer).
            is_valid: Optional extra acceptance test on the arm angles (e.g. collision-free).

        Returns:
            The result; ``success`` is False (never an exception) for unreachable targets.
        """
        index = self.index
        rng = rng or np.random.default_rng(0)
        physics = self._physics
        qpos = physics.data.qpos
        if data is not None:
            qpos[:] = data.qpos
        if seed is None:
            seed = index.arm_qpos(data) if data is not None else HOME_QPOS
        target_pos = np.asarray(target_pos, dtype=float)
        quat = None if target_quat is None else np.asarray(target_quat, dtype=float)
        if quat is not None:
            quat = quat / np.linalg.norm(quat)
        best: IKResult | None = None
        reference = np.asarray(seed, dtype=float)
        seeds = [reference]
        seeds += [rng.uniform(*np.clip(index.limits.T, -np.pi, np.pi)) for _ in range(restarts)]
        for attempt, start in enumerate(seeds, 1):
            qpos[index.qpos_adr] = start
            result = self._attempt(target_pos, quat, reference)
            if result.success and is_valid is not None and not is_valid(result.qpos):
                result = dataclasses.replace(result, success=False, message="invalid")
            result = dataclasses.replace(result, attempts=attempt)
            if result.success:
                return result
            if best is None or result.pos_err + result.rot_err < best.pos_err + best.rot_err:
                best = result
        assert best is not None
        return dataclasses.replace(best, attempts=len(seeds))

    def linear_path(
        self,
        start: np.ndarray,
        target_pos: np.ndarray,
        target_quat: np.ndarray | None = None,
        *,
        data: mujoco.MjData | None = None,
        step: float = LINEAR_STEP,
        max_jump: float = MAX_JOINT_JUMP,
        is_valid: Callable[[np.ndarray], bool] | None = None,
    ) -> CartesianPath:
        """Waypoints that move the tcp in a straight line (and slerp) to a pose.

        Each intermediate pose is solved from the previous solution (no restarts), so the
        arm stays on one IK branch; a jump larger than ``max_jump`` between neighbours, an
        unreachable pose or a failed ``is_valid`` stops the path. Time it with
        ``time_parameterize(path, stop_at_waypoints=False)``.

        Args:
            start: Arm angles at the start, shape (6,), rad.
            target_pos: Final tcp position, shape (3,), m.
            target_quat: Final tcp orientation (w, x, y, z); None keeps the start's.
            data: State for the other joints (only read).
            step: Largest tcp displacement between waypoints, m.
            max_jump: Largest joint change between waypoints, rad.
            is_valid: Optional acceptance test on each waypoint.
        """
        index = self.index
        qpos = self._physics.data.qpos
        if data is not None:
            qpos[:] = data.qpos
        qpos[index.qpos_adr] = start
        model, scratch = self._physics.model.ptr, self._physics.data.ptr
        mujoco.mj_kinematics(model, scratch)
        pos0 = scratch.site_xpos[index.tcp_site_id].copy()
        quat0 = np.empty(4)
        mujoco.mju_mat2Quat(quat0, scratch.site_xmat[index.tcp_site_id])
        quat1 = quat0 if target_quat is None else np.asarray(target_quat, float)
        quat1 = quat1 / np.linalg.norm(quat1)
        target_pos = np.asarray(target_pos, dtype=float)
        turn = _quat_angle(quat0, quat1)
        n = max(1, int(np.ceil(max(np.linalg.norm(target_pos - pos0) / step, turn / 0.05))))
        path = [np.asarray(start, dtype=float)]
        for k in range(1, n + 1):
            t = k / n
            qpos[index.qpos_adr] = path[-1]
            result = self._attempt(pos0 + t * (target_pos - pos0), slerp(quat0, quat1, t), path[-1])
            if not result.success:
                return CartesianPath(False, np.array(path), f"waypoint {k}/{n}: {result.message}")
            if np.max(np.abs(result.qpos - path[-1])) > max_jump:
                return CartesianPath(False, np.array(path), f"waypoint {k}/{n}: branch jump")
            if is_valid is not None and not is_valid(result.qpos):
                return CartesianPath(False, np.array(path), f"waypoint {k}/{n}: invalid")
            path.append(result.qpos)
        return CartesianPath(True, np.array(path))

    def _attempt(
        self, target_pos: np.ndarray, quat: np.ndarray | None, reference: np.ndarray
    ) -> IKResult:
        index = self.index
        physics = self._physics
        logger = logging.getLogger("absl")
        level = logger.level
        logger.setLevel(logging.ERROR)  # dm_control warns on every non-converged attempt
        try:
            inverse_kinematics.qpos_from_site_pose(
                physics,
                index.tcp_site,
                target_pos=target_pos,
                target_quat=quat,
                joint_names=list(index.joint_names),
                tol=SOLVER_TOLERANCE,
                max_steps=MAX_STEPS,
                inplace=True,
            )
        finally:
            logger.setLevel(level)
        q = wrap_into_limits(physics.data.qpos[index.qpos_adr], index.limits, reference)
        physics.data.qpos[index.qpos_adr] = q
        model, data = physics.model.ptr, physics.data.ptr
        mujoco.mj_kinematics(model, data)
        pos_err = float(np.linalg.norm(data.site_xpos[index.tcp_site_id] - target_pos))
        rot_err = 0.0
        if quat is not None:
            reached = np.empty(4)
            mujoco.mju_mat2Quat(reached, data.site_xmat[index.tcp_site_id])
            rot_err = _quat_angle(reached, quat)
        in_limits = bool(np.all((q >= index.limits[:, 0]) & (q <= index.limits[:, 1])))
        ok = pos_err <= POSITION_TOLERANCE and rot_err <= ORIENTATION_TOLERANCE
        message = "" if ok and in_limits else ("joint limits" if ok else "unreachable")
        return IKResult(ok and in_limits, q.copy(), pos_err, rot_err, 1, message)


def solve_ik(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    target_pos: np.ndarray,
    target_quat: np.ndarray | None = None,
    **kwargs,
) -> IKResult:
    """One-off IK query (builds an :class:`IKSolver`; keep one for repeated queries)."""
    return IKSolver(model).solve(target_pos, target_quat, data=data, **kwargs)


def top_down_quat(yaw: float = 0.0) -> np.ndarray:
    """Orientation (w, x, y, z) of a tcp pointing straight down.

    The gripper's z (approach) points to world -z; its fingers close along the world y axis
    turned by ``yaw`` (rad) about world z. The home pose is ``top_down_quat(±pi / 2)``.
    """
    # Rotation by pi about world x maps z to -z and y to -y; then yaw about world z.
    flip = np.array([0.0, 1.0, 0.0, 0.0])
    yaw_quat = np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
    out = np.empty(4)
    mujoco.mju_mulQuat(out, yaw_quat, flip)
    return out

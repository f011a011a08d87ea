"""Tracking a timed joint trajectory with the arm's position actuators, in physics.

Each physics step the arm actuators receive the reference position plus a velocity
feed-forward term, ``ctrl = q_ref + (kv / kp) * qd_ref``, which turns the position servo
``kp (ctrl - q) - kv qd`` into ``kp (q_ref - q) + kv (qd_ref - qd)``. The state only changes
through :func:`mujoco.mj_step`: nothing is teleported. After the trajectory ends the final
reference is held until the arm settles, or a timeout is declared. Divergence (non-finite
state, or a MuJoCo bad-qpos/qvel/qacc warning, after which MuJoCo resets the data) is
reported as ``"unstable"``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from skillkg_env.sim.robot.model import RobotIndex
from skillkg_env.sim.robot.trajectory import Trajectory

SETTLE_TOLERANCE = 0.005  # rad, final |q - q_goal| (max over joints) to count as reached
SETTLE_VELOCITY = 0.05  # rad/s, max |qd| to count as settled
SETTLE_TIMEOUT = 1.0  # s, time allowed after the trajectory's end
DIVERGENCE_CHECK_EVERY = 10  # physics steps between divergence checks
#: The MuJoCo warnings that mean the simulation diverged (MuJoCo then resets the data).
DIVERGENCE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
)

StepCallback = Callable[[mujoco.MjModel, mujoco.MjData], bool | None]


@dataclass(frozen=True)
class TrackResult:
    """Outcome of tracking a trajectory.

    Attributes:
        status: ``"reached"``, ``"timeout"`` (did not settle), ``"stopped"`` (the step
            callback asked to stop) or ``"unstable"`` (the simulation diverged).
        max_error: Largest joint tracking error along the way, max over joints, rad.
        final_error: Distance to the final waypoint at the end, max over joints, rad.
        sim_time: Simulated time spent, s.
        steps: Physics steps taken.
    """

    status: str
    max_error: float
    final_error: float
    sim_time: float
    steps: int

    @property
    def success(self) -> bool:
        """True when the goal was reached."""
        return self.status == "reached"


def divergence_count(data: mujoco.MjData) -> int:
    """How many divergence warnings (:data:`DIVERGENCE_WARNINGS`) ``data`` has raised."""
    return sum(data.warning[w].number for w in DIVERGENCE_WARNINGS)


def track(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    trajectory: Trajectory,
    *,
    index: RobotIndex | None = None,
    tolerance: float = SETTLE_TOLERANCE,
    settle_timeout: float = SETTLE_TIMEOUT,
    step_callback: StepCallback | None = None,
) -> TrackResult:
    """Drive the arm along ``trajectory`` by stepping the simulation.

    Args:
        model: The scene model.
        data: The live state; advanced in place.
        trajectory: Timed reference (see
            :func:`~skillkg_env.sim.robot.trajectory.time_parameterize`).
        index: The robot index (built when omitted).
        tolerance: Final joint error that counts as reached, rad.
        settle_timeout: Extra simulated time allowed to settle after the end, s.
        step_callback: Called after every step as ``callback(model, data)``; returning True
            stops tracking with status ``"stopped"`` (e.g. a guarded move that felt contact).

    Returns:
        The tracking outcome; the gripper and all other actuators keep their controls.
    """
    index = index or RobotIndex.from_model(model)
    dt = model.opt.timestep
    n_track = int(np.ceil(trajectory.duration / dt))
    n_total = n_track + int(np.ceil(settle_timeout / dt))
    times = (np.arange(n_total) + 1) * dt
    q_ref, qd_ref = trajectory.sample(times)
    ctrl = q_ref + (index.kv / index.kp) * qd_ref
    goal = trajectory.waypoints[-1]
    warnings0 = divergence_count(data)
    qadr, dadr, act = index.qpos_adr, index.dof_adr, index.actuator_ids
    max_error = 0.0
    status = "timeout"
    steps = 0
    for k in range(n_total):
        data.ctrl[act] = ctrl[k]
        mujoco.mj_step(model, data)
        steps = k + 1
        q = data.qpos[qadr]
        error = float(np.max(np.abs(q - q_ref[k])))
        checking = k % DIVERGENCE_CHECK_EVERY == 0 or k == n_total - 1
        if checking and (not np.isfinite(error) or divergence_count(data) > warnings0):
            status = "unstable"
            break
        max_error = max(max_error, error)
        if step_callback is not None and step_callback(model, data):
            status = "stopped"
            break
        if k >= n_track - 1:
            settled = np.max(np.abs(q - goal)) <= tolerance
            if settled and np.max(np.abs(data.qvel[dadr])) <= SETTLE_VELOCITY:
                status = "reached"
                break
    final = data.qpos[qadr]
    final_error = float(np.max(np.abs(final - goal))) if np.all(np.isfinite(final)) else np.inf
    return TrackResult(status, max_error, final_error, steps * dt, steps)


def hold(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    duration: float,
    *,
    step_callback: StepCallback | None = None,
) -> TrackResult:
    """Step ``duration`` seconds with the current controls (e.g. while the gripper closes).

    Returns:
        A result with status ``"reached"`` (ran to the end), ``"stopped"`` or ``"unstable"``.
    """
    n = int(np.ceil(duration / model.opt.timestep))
    warnings0 = divergence_count(data)
    for k in range(n):
        mujoco.mj_step(model, data)
        if (k % DIVERGENCE_CHECK_EVERY == 0 or k == n - 1) and divergence_count(data) > warnings0:
            return TrackResult("unstable", np.inf, np.inf, (k + 1) * model.opt.timestep, k + 1)
        if step_callback is not None and step_callback(model, data):
            return TrackResult("stopped", 0.0, 0.0, (k + 1) * model.opt.timestep, k + 1)
    return TrackResult("reached", 0.0, 0.0, n * model.opt.timestep, n)

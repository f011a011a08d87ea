"""Time parameterisation of joint-space paths.

:func:`time_parameterize` turns waypoints into a :class:`Trajectory`. The path is cut into
*moves*: by default one per straight segment, so the arm comes to rest at every waypoint (the
right choice for sparse planner output); with ``stop_at_waypoints=False`` the whole path is one
move that glides through its waypoints (the right choice for dense Cartesian paths from
:meth:`~skillkg_env.sim.robot.ik.IKSolver.linear_path`).

Each move is traversed along its polyline by a path parameter ``s`` measured in seconds at
full speed: a segment whose slowest joint needs ``max_j |dq_j| / v_j`` seconds has that length.
Moving ``s`` at rate 1 therefore keeps every joint within its velocity limit and synchronises
the joints; ``s`` follows a trapezoidal (or, when short, triangular) profile whose
acceleration keeps every joint within its acceleration limit. Direction changes at a glided
waypoint are not smoothed, so dense paths should turn gently.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skillkg_env.sim.robot.model import PLANNING_ACCELERATION, PLANNING_VELOCITY


@dataclass(frozen=True)
class Trajectory:
    """A timed joint trajectory through waypoints.

    Attributes:
        waypoints: Shape (n, 6), rad.
        arc: Path parameter at each waypoint, cumulative over the path, shape (n,), s.
        moves: Waypoint index at which each move starts and ends, shape (m, 2).
        durations: Time of each move, shape (m,), s.
        ramps: Acceleration time of each move's trapezoid, shape (m,), s.
    """

    waypoints: np.ndarray
    arc: np.ndarray
    moves: np.ndarray
    durations: np.ndarray
    ramps: np.ndarray

    @property
    def starts(self) -> np.ndarray:
        """Start time of each move and the end time, shape (m + 1,), s."""
        return np.concatenate([[0.0], np.cumsum(self.durations)])

    @property
    def duration(self) -> float:
        """Total time, s."""
        return float(np.sum(self.durations))

    def sample(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities at times ``t`` (s), shapes (..., 6), rad and rad/s."""
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        if len(self.durations) == 0:
            q = np.broadcast_to(self.waypoints[0], (*t.shape, 6)).copy()
            return q, np.zeros_like(q)
        starts = self.starts
        move = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self.durations) - 1)
        tau = t - starts[move]
        total, ramp = self.durations[move], self.ramps[move]
        first, last = self.moves[move, 0], self.moves[move, 1]
        length = self.arc[last] - self.arc[first]
        peak = length / (total - ramp)  # peak rate of s (1 for a full trapezoid)
        accel = peak / ramp
        s = np.where(
            tau < ramp,
            0.5 * accel * tau**2,
            np.where(
                tau <= total - ramp,
                0.5 * accel * ramp**2 + peak * (tau - ramp),
                length - 0.5 * accel * (total - tau) ** 2,
            ),
        )
        rate = np.where(
            tau < ramp, accel * tau, np.where(tau <= total - ramp, peak, accel * (total - tau))
        )
        position = self.arc[first] + s
        segment = np.searchsorted(self.arc, position, side="right") - 1
        segment = np.clip(segment, first, last - 1)
        seg_len = self.arc[segment + 1] - self.arc[segment]
        safe = np.where(seg_len > 0, seg_len, 1.0)
        fraction = np.where(seg_len > 0, (position - self.arc[segment]) / safe, 0.0)
        delta = self.waypoints[segment + 1] - self.waypoints[segment]
        q = self.waypoints[segment] + np.clip(fraction, 0.0, 1.0)[..., None] * delta
        qd = (rate / safe * (seg_len > 0))[..., None] * delta
        return q, qd


def time_parameterize(
    path: np.ndarray,
    max_velocity: np.ndarray = PLANNING_VELOCITY,
    max_acceleration: np.ndarray = PLANNING_ACCELERATION,
    *,
    stop_at_waypoints: bool = True,
) -> Trajectory:
    """Time a joint path under per-joint velocity and acceleration limits.

    Args:
        path: Waypoints, shape (n, 6), rad.
        max_velocity: Per-joint speed limits, shape (6,), rad/s.
        max_acceleration: Per-joint acceleration limits, shape (6,), rad/s^2.
        stop_at_waypoints: Come to rest at every waypoint (True) or glide through them.

    Returns:
        The trajectory; along every straight segment each joint respects both limits.
    """
    path = np.asarray(path, dtype=float).reshape(-1, 6)
    max_velocity = np.asarray(max_velocity, dtype=float)
    max_acceleration = np.asarray(max_acceleration, dtype=float)
    delta = np.abs(np.diff(path, axis=0))
    lengths = np.max(delta / max_velocity, axis=1) if len(delta) else np.zeros(0)
    arc = np.concatenate([[0.0], np.cumsum(lengths)])
    n_seg = len(lengths)
    if stop_at_waypoints:
        moves = np.array([[i, i + 1] for i in range(n_seg)], dtype=int).reshape(-1, 2)
    else:
        moves = np.array([[0, n_seg]] if n_seg else [], dtype=int).reshape(-1, 2)
    durations, ramps = [], []
    for first, last in moves:
        length = arc[last] - arc[first]
        if length <= 1e-12:
            durations.append(1e-3)
            ramps.append(5e-4)
            continue
        # Largest rate of change of s' keeping every joint within its acceleration limit.
        accel = np.inf
        for seg in range(first, last):
            moving = delta[seg] > 1e-12
            if moving.any() and lengths[seg] > 0:
                ratio = max_acceleration[moving] * lengths[seg] / delta[seg][moving]
                accel = min(accel, float(np.min(ratio)))
        if 1.0 / accel >= length:  # triangular: never reaches full speed
            ramp = float(np.sqrt(length / accel))
            durations.append(2 * ramp)
        else:
            ramp = 1.0 / accel
            durations.append(length + ramp)
        ramps.append(ramp)
    return Trajectory(path, arc, moves, np.array(durations), np.array(ramps))

"""The UR5 + 2F-85 robot: its model and the algorithms that move it, independent of any task.

* :mod:`~skillkg_env.sim.robot.model`: files, names, limits, DH parameters, the pads,
  :class:`RobotIndex`.
* :mod:`~skillkg_env.sim.robot.ik`: tcp inverse kinematics and straight-line paths.
* :mod:`~skillkg_env.sim.robot.planning`: collision checking and RRTConnect planning.
* :mod:`~skillkg_env.sim.robot.trajectory`: time parameterisation of joint paths.
* :mod:`~skillkg_env.sim.robot.control`: trajectory tracking in physics.

Nothing here knows the make-drink world (:mod:`skillkg_env.sim.world`); the robot in a world
is :mod:`skillkg_env.sim.motion`.
"""

from skillkg_env.sim.robot.control import TrackResult, hold, track
from skillkg_env.sim.robot.ik import CartesianPath, IKResult, IKSolver, solve_ik, top_down_quat
from skillkg_env.sim.robot.model import RobotIndex
from skillkg_env.sim.robot.planning import (
    CheckerConfig,
    CollisionChecker,
    JointPlanner,
    PlannerConfig,
    PlanResult,
)
from skillkg_env.sim.robot.trajectory import Trajectory, time_parameterize

__all__ = [
    "CartesianPath",
    "CheckerConfig",
    "CollisionChecker",
    "IKResult",
    "IKSolver",
    "JointPlanner",
    "PlanResult",
    "PlannerConfig",
    "RobotIndex",
    "TrackResult",
    "Trajectory",
    "hold",
    "solve_ik",
    "time_parameterize",
    "top_down_quat",
    "track",
]

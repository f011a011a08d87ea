"""The robot moving in a world: paths, the tracking of them in physics, the grasp.

* :mod:`~skillkg_env.sim.motion.errors`: :class:`PrimitiveError` and its :data:`REASONS`.
* :mod:`~skillkg_env.sim.motion.paths`: :class:`PathPlanner`, joint waypoints for the arm in
  its world (deterministic strategies first, RRTConnect last), never stepping.
* :mod:`~skillkg_env.sim.motion.robot`: :class:`Robot`, which moves the arm along those paths
  through its actuators, checks contacts, and grasps and releases.

Built on :mod:`skillkg_env.sim.robot` (the robot's model and algorithms) and
:mod:`skillkg_env.sim.world` (what it moves in).
"""

from skillkg_env.sim.motion.errors import REASONS, PrimitiveError
from skillkg_env.sim.motion.paths import Arm, PathPlanner
from skillkg_env.sim.motion.robot import Allowed, Robot

__all__ = ["REASONS", "Allowed", "Arm", "PathPlanner", "PrimitiveError", "Robot"]

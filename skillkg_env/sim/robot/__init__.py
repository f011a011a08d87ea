"""The UR5 + 2F-85 robot: its model and the algorithms that move it, independent of any task.

* :mod:`~skillkg_env.sim.robot.model`: files, names, limits, DH parameters, the pads,
  :class:`RobotIndex`.
* :mod:`~skillkg_env.sim.robot.ik`: tcp inverse kinematics and straight-line paths.
* :mod:`~skillkg_env.sim.robot.planning`: collision checking and RRTConnect planning.
* :mod:`~skillkg_env.sim.robot.trajectory`: time parameterisation of joint paths.
* :mod:`~skillkg_env.sim.robot.control`: trajectory tracking in physics.

Nothing here knows the make-drink world (:mod:`skillkg_env.sim.world`); the robot in a world
is :mod:`skillkg_env.sim.motion`. The public names are re-exported by :mod:`skillkg_env.sim`;
nothing is imported here.
"""

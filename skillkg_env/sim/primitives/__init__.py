"""The action primitives of the make-drink templates, executed in physics.

:func:`~skillkg_env.sim.primitives.dispatch.run_step` runs one action step (``pick``,
``place``, ``pour``, ``scoop``, ``stir``, ``dip``, ``swirl``) on a
:class:`~skillkg_env.sim.motion.robot.Robot`. Every primitive goes IK -> planning -> tracking
with the arm's actuators (nothing is teleported); the modules:

* :mod:`~skillkg_env.sim.primitives.dispatch`: the step dispatcher and its outcome.
* :mod:`~skillkg_env.sim.primitives.geometry`: grasps, the spoon's orientations, pose
  arithmetic.
* :mod:`~skillkg_env.sim.primitives.candidates`: the try-each-candidate-way loop.
* :mod:`~skillkg_env.sim.primitives.carry`: pick, place on an area, place into the cup.
* :mod:`~skillkg_env.sim.primitives.pour`: pour a container, the kettle or the spoon.
* :mod:`~skillkg_env.sim.primitives.scoop`: scoop with the spoon (the pin abstraction).
* :mod:`~skillkg_env.sim.primitives.mix`: stir, dip, swirl.

A primitive checks only what the robot can physically tell (is the object in the gripper,
do the pads touch it, did the object land where it was put, did the pour spill); whether the
task got done is for :mod:`skillkg_env.sim.goals`.

Abstractions, each triggered by the geometric state and documented where it lives: the grasp
weld (both pads touch the object) and the scoop's pins (:mod:`skillkg_env.sim.world.welds`),
the stiff tea-bag string and the full stock containers (:mod:`skillkg_env.sim.world.build`).
"""

from skillkg_env.sim.primitives.dispatch import PRIMITIVES, PrimitiveOutcome, run_step

__all__ = ["PRIMITIVES", "PrimitiveOutcome", "run_step"]

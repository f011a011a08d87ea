"""Simulation layer of SkillKG-Gym: the make-drink world in MuJoCo, the UR5 acting in it.

Sub-packages by concept, each depending only on the ones above it in this list:

* :mod:`~skillkg_env.sim.robot`: the UR5 + gripper model and its algorithms (IK, collision
  checking and planning, time parameterisation, tracking).
* :mod:`~skillkg_env.sim.world`: a task's world (objects, particles, the scene, its welds,
  randomisation, the build from the catalogue) and the queries on its state.
* :mod:`~skillkg_env.sim.motion`: the robot in a world (paths, motions, the grasp).
* :mod:`~skillkg_env.sim.primitives`: the action primitives and the step dispatcher.
* :mod:`~skillkg_env.sim.goals`: the goal checks and the trace they read.

Beside them: :mod:`~skillkg_env.sim.executor` (the physics execution backend),
:mod:`~skillkg_env.sim.render` (pictures and videos), :mod:`~skillkg_env.sim.cli` (``skillkg
sim``), and two shared leaves, :mod:`~skillkg_env.sim.frames` (rotations) and
:mod:`~skillkg_env.sim.naming` (how scene elements are named).

Offscreen rendering needs ``MUJOCO_GL`` set before mujoco is first imported; importing this
package sets it to ``egl`` unless the caller chose another backend, and loads Triton (if
installed) before the GL libraries, which otherwise crash the process together.
"""

import contextlib
import os

os.environ.setdefault("MUJOCO_GL", "egl")

# Mesa's EGL and OSMesa drivers (loaded by dm_control's renderer) and Triton (loaded by torch's
# compiler stack, which torch_geometric imports) both carry LLVM: loading Triton after Mesa
# crashes the process with a segmentation fault, loading it first is fine. So Triton, when it
# is installed, is loaded here, before any GL library.
with contextlib.suppress(ImportError):
    import triton  # noqa: F401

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
from skillkg_env.sim.world.particles import ParticleSpec
from skillkg_env.sim.world.scene import (
    AREAS,
    ObjectSpec,
    area_position,
    build_scene,
    compile_scene,
    make_scene,
    reset_home,
)
from skillkg_env.sim.world.welds import engage_grasp_weld, release_grasp_weld

__all__ = [
    "AREAS",
    "CartesianPath",
    "CheckerConfig",
    "CollisionChecker",
    "IKResult",
    "IKSolver",
    "JointPlanner",
    "ObjectSpec",
    "ParticleSpec",
    "PlanResult",
    "PlannerConfig",
    "RobotIndex",
    "TrackResult",
    "Trajectory",
    "area_position",
    "build_scene",
    "compile_scene",
    "engage_grasp_weld",
    "hold",
    "make_scene",
    "release_grasp_weld",
    "reset_home",
    "solve_ik",
    "time_parameterize",
    "top_down_quat",
    "track",
]

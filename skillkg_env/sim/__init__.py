"""Simulation layer of SkillKG-Gym: scene composition, robot model and robot control.

Modules, kept apart in dm_control style:

* :mod:`~skillkg_env.sim.robot`: UR5 + gripper constants, DH kinematics, :class:`RobotIndex`.
* :mod:`~skillkg_env.sim.objects`: factory of containers, tools and packaging (MJCF).
* :mod:`~skillkg_env.sim.particles`: particle sets for liquids and powders.
* :mod:`~skillkg_env.sim.scene`: :func:`build_scene` and the four areas.
* :mod:`~skillkg_env.sim.ik`: tcp inverse kinematics.
* :mod:`~skillkg_env.sim.planning`: collision checking and RRTConnect planning.
* :mod:`~skillkg_env.sim.trajectory`: time parameterisation of joint paths.
* :mod:`~skillkg_env.sim.control`: trajectory tracking in physics.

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

from skillkg_env.sim.control import TrackResult, hold, track
from skillkg_env.sim.ik import CartesianPath, IKResult, IKSolver, solve_ik, top_down_quat
from skillkg_env.sim.particles import ParticleSpec
from skillkg_env.sim.planning import (
    CheckerConfig,
    CollisionChecker,
    JointPlanner,
    PlannerConfig,
    PlanResult,
)
from skillkg_env.sim.robot import RobotIndex
from skillkg_env.sim.scene import (
    AREAS,
    ObjectSpec,
    area_position,
    build_scene,
    compile_scene,
    engage_grasp_weld,
    make_scene,
    release_grasp_weld,
    reset_home,
)
from skillkg_env.sim.trajectory import Trajectory, time_parameterize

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

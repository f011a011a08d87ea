"""How the elements of a composed scene are named: the conventions shared across the sim.

The world is built by these names (:mod:`~skillkg_env.sim.world`), and the robot's index, the
collision checker, the primitives and the goal checks find (or ignore) elements by them:

* the arm's elements under :data:`ROBOT_PREFIX`, the gripper's under :data:`GRIPPER_PREFIX`;
* an object's elements under ``<name>/`` (its free body is the attachment frame ``<name>/``,
  its sites ``<name>/grasp``, ``<name>/mouth``, ``<name>/cavity``), its free joint
  ``<name>_freejoint``, its grasp weld :func:`grasp_weld_name`;
* a particle's body :func:`particle_name` (``<owner>_particle_<i>``), found by
  :data:`PARTICLE_TAG`; a scoop's pin weld :func:`pin_weld_name`.
"""

from __future__ import annotations

ROBOT_PREFIX = "ur5/"  # the arm is attached under this namespace
GRIPPER_PREFIX = "ur5/gripper/"  # the gripper is attached to the arm's flange under this one
PARTICLE_TAG = "_particle_"  # in the name of every particle body (and of nothing else)
GRASP_WELD_SUFFIX = "_grasp_weld"  # inactive weld gripper base -> object, one per object
PIN_WELD = "_pin_"  # in the names of the scoop's pin welds spoon -> stock particle


def object_frame(name: str) -> str:
    """The name of object ``name``'s free body (its attachment frame)."""
    return f"{name}/"


def particle_name(prefix: str, index: int) -> str:
    """The body name of particle ``index`` of a group whose names start with ``prefix``."""
    return f"{prefix}{PARTICLE_TAG}{index:03d}"


def grasp_weld_name(name: str) -> str:
    """The name of the weld that can hold object ``name`` in the gripper."""
    return f"{name}{GRASP_WELD_SUFFIX}"


def pin_weld_name(spoon: str, particle: str) -> str:
    """The name of the weld that can pin particle body ``particle`` to ``spoon``."""
    return f"{spoon}{PIN_WELD}{particle}"

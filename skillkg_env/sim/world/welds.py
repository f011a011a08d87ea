"""The welds of the simulation's two abstractions: the grasp weld and the scoop's pins.

Both are declared inactive when the scene is composed and engaged by the robot at the current
relative pose of their two bodies (:func:`engage_weld`), so nothing jumps:

* **Grasp weld** ``<object>_grasp_weld`` (one per object, gripper base -> object; declared by
  :func:`add_grasp_weld`): :func:`engage_grasp_weld` locks the object to the gripper once the
  closed fingers touch it with both pads (see :class:`skillkg_env.sim.motion.robot.Robot`);
  :func:`release_grasp_weld` frees it.
* **Pin weld** ``<spoon>_pin_<particle>`` (spoon -> each stock particle; declared by
  :func:`skillkg_env.sim.world.models.add_pin_welds`): the scoop pins a spoonful to the bowl
  (:mod:`skillkg_env.sim.primitives.scoop`); :func:`release_pins` lets it fall.

The relative pose is written into ``model.eq_data`` (so it is per model, not per data).
"""

from __future__ import annotations

from collections.abc import Iterable

import mujoco
import numpy as np
from dm_control import mjcf

from skillkg_env.sim.naming import PIN_WELD, grasp_weld_name

GRASP_WELD_SOLREF = "0.01 1"  # time constant s, damping ratio of an engaged grasp weld
PIN_SOLREF = "0.02 1"  # time constant s, damping ratio of a pin weld (soft: no jolt)


def add_grasp_weld(
    root: mjcf.RootElement, name: str, gripper_base: mjcf.Element, frame: mjcf.Element
) -> None:
    """Declare object ``name``'s inactive grasp weld from the gripper base to its frame."""
    root.equality.add(
        "weld",
        name=grasp_weld_name(name),
        body1=gripper_base,
        body2=frame,
        active=False,
        solref=GRASP_WELD_SOLREF,
    )


def engage_weld(model: mujoco.MjModel, data: mujoco.MjData, weld: int) -> None:
    """Activate weld ``weld`` at the current relative pose of its two bodies."""
    b1, b2 = model.eq_obj1id[weld], model.eq_obj2id[weld]
    r1 = data.xmat[b1].reshape(3, 3)
    rel_quat, neg = np.empty(4), np.empty(4)
    mujoco.mju_negQuat(neg, data.xquat[b1])
    mujoco.mju_mulQuat(rel_quat, neg, data.xquat[b2])
    eq = model.eq_data[weld]
    eq[0:3] = 0.0  # anchor: body2's origin
    eq[3:6] = r1.T @ (data.xpos[b2] - data.xpos[b1])  # the anchor in body1's frame
    eq[6:10] = rel_quat  # body2's orientation relative to body1
    eq[10] = 1.0  # torque scale
    eq[11] = 0.0  # an explicit relative pose (mj_setConst must not recompute it)
    data.eq_active[weld] = 1


def grasp_weld_id(model: mujoco.MjModel, name: str) -> int:
    """Id of the (initially inactive) weld that can hold object ``name`` in the gripper."""
    weld = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, grasp_weld_name(name))
    if weld < 0:
        raise KeyError(f"no grasp weld for an object named {name!r} in the scene")
    return weld


def engage_grasp_weld(model: mujoco.MjModel, data: mujoco.MjData, name: str) -> None:
    """Weld object ``name`` to the gripper base at their current relative pose.

    The grasp abstraction: call it once the gripper has physically closed on the object;
    the weld then carries the object (and whatever rests in it) rigidly with the gripper.
    """
    engage_weld(model, data, grasp_weld_id(model, name))


def release_grasp_weld(model: mujoco.MjModel, data: mujoco.MjData, name: str) -> None:
    """Deactivate the grasp weld of object ``name``."""
    data.eq_active[grasp_weld_id(model, name)] = 0


def welded(model: mujoco.MjModel, data: mujoco.MjData, names: Iterable[str]) -> list[str]:
    """Which of the objects ``names`` are welded to the gripper now, in the given order."""
    return [n for n in names if data.eq_active[grasp_weld_id(model, n)]]


def pin_weld_ids(model: mujoco.MjModel, spoon: str) -> dict[int, int]:
    """Particle body id -> id of its pin weld to ``spoon`` (stock particles only)."""
    prefix = f"{spoon}{PIN_WELD}"
    out = {}
    for weld in range(model.neq):
        if model.equality(weld).name.startswith(prefix):
            out[int(model.eq_obj2id[weld])] = weld
    return out


def release_pins(model: mujoco.MjModel, data: mujoco.MjData, spoon: str) -> int:
    """Release every pin of ``spoon``; returns how many were engaged."""
    count = 0
    for weld in pin_weld_ids(model, spoon).values():
        count += int(data.eq_active[weld])
        data.eq_active[weld] = 0
    return count

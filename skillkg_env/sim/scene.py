"""Scene composition: the platform, the UR5 + gripper, and the objects at their areas.

:func:`build_scene` returns a :class:`dm_control.mjcf.RootElement` (the platform of
``assets/platform.xml`` with the robot and one free body per object attached, particles
inside their containers, and a ``home`` keyframe); :func:`compile_scene` turns it into a
:class:`mujoco.MjModel`. Names: robot elements under ``ur5/`` and ``ur5/gripper/``, an
object's elements under ``<object name>/`` (its sites ``<name>/grasp``, ``<name>/mouth``,
``<name>/cavity``), particles ``<owner>_particle_<i>``, the areas' sites by their own names.

Each object also gets an inactive weld ``<name>_grasp_weld`` from the gripper base: the grasp
abstraction. :func:`engage_grasp_weld` locks the object to the gripper at their current
relative pose (call it once the fingers have closed on it); :func:`release_grasp_weld` frees it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from dm_control import mjcf

from skillkg_env.sim import objects, robot
from skillkg_env.sim.particles import PARTICLE_TAG, ParticleSpec, add_particles, pack

PLATFORM_XML = robot.ASSETS_DIR / "platform.xml"
TABLE_TOP_Z = 0.75  # m, height of the table surface
ROBOT_BASE_POS = (0.0, 0.0, TABLE_TOP_Z)  # m; base frame along the world frame
# The paper's four fixed areas (section 6.2): centres on the table top, world x y in m, as the
# make-drink catalogue (kg/makedrink/data/make_drink.toml, scene section) places them: x away
# from the robot, y to its left, origin below the UR5 base.
AREAS: dict[str, tuple[float, float]] = {
    "production_area": (0.50, 0.00),
    "material_area_1": (0.35, 0.30),
    "material_area_2": (0.35, -0.30),
    "stirring_area": (0.65, 0.22),
}
AREA_SIZE = (0.2, 0.2)  # m, x y extent of each area's marker square
DROP_CLEARANCE = 0.0005  # m, objects start this far above the table
FRONT_CAMERA = "front"
GRASP_WELD_SUFFIX = "_grasp_weld"  # inactive weld gripper base -> object, one per object
GRASP_WELD_SOLREF = "0.01 1"  # time constant s, damping ratio of an engaged grasp weld


@dataclass(frozen=True)
class ObjectSpec:
    """One object of a scene.

    Attributes:
        name: Unique name; its elements are named ``<name>/...``.
        kind: A tool (``cup``, ``kettle``, ``spoon``) or a packaging (``jar``, ``tin``,
            ``sachet``, ``tea_bag``, ``can``, ``bottle``, ``carton``).
        size: Extents (x, y, z) in m, as the catalogue gives them (see
            :mod:`skillkg_env.sim.objects`; round objects: diameter, diameter, height).
        mass: Mass of the empty object, kg.
        rgba: Colour.
        area: One of :data:`AREAS`.
        particles: Contents (a liquid or powder), or None when empty.
        offset: Position of the object's base centre relative to the area centre, x y in m.
        yaw: Rotation about the vertical, rad (0: the object's +x along world +x).
    """

    name: str
    kind: str
    size: tuple[float, ...]
    mass: float
    rgba: tuple[float, float, float, float]
    area: str
    particles: ParticleSpec | None = None
    offset: tuple[float, float] = (0.0, 0.0)
    yaw: float = 0.0


def area_position(area: str) -> np.ndarray:
    """World position of an area's centre on the table surface, shape (3,), m."""
    if area not in AREAS:
        raise ValueError(f"unknown area {area!r}; choose one of {list(AREAS)}")
    x, y = AREAS[area]
    return np.array([x, y, TABLE_TOP_Z])


def _validate(specs: Sequence[ObjectSpec]) -> None:
    seen: set[str] = set()
    for spec in specs:
        if not spec.name or "/" in spec.name or PARTICLE_TAG in spec.name:
            raise ValueError(
                f"object name {spec.name!r} must be non-empty, without '/' or {PARTICLE_TAG!r}"
            )
        if spec.name in seen or spec.name in ("ur5", *AREAS, "table", "floor"):
            raise ValueError(f"object name {spec.name!r} is already used in the scene")
        seen.add(spec.name)
        if spec.kind not in objects.FACTORIES:
            raise ValueError(
                f"object {spec.name!r}: unknown kind {spec.kind!r}; "
                f"choose one of {sorted(objects.FACTORIES)}"
            )
        area_position(spec.area)
        if spec.particles is not None and objects.cavity(spec.kind, spec.size) is None:
            raise ValueError(f"object {spec.name!r}: a {spec.kind} cannot hold particles")


def _robot() -> mjcf.RootElement:
    arm = mjcf.from_path(str(robot.UR5_XML))
    for key in arm.find_all("key"):  # replaced by the scene-level keyframe
        key.remove()
    gripper = mjcf.from_path(str(robot.GRIPPER_XML))
    arm.find("site", robot.FLANGE_SITE).attach(gripper)
    return arm


def build_scene(specs: Sequence[ObjectSpec] = ()) -> mjcf.RootElement:
    """Compose the platform, the robot and the objects.

    Args:
        specs: The objects, each placed upright at its area (plus offset and yaw); their
            particles are packed inside them from the bottom up.

    Returns:
        The scene root, with a ``home`` keyframe (arm at :data:`robot.HOME_QPOS`, gripper
        open, objects where they were placed).

    Raises:
        ValueError: On a duplicate or malformed name, an unknown kind or area, or particles
            that do not fit their container.
    """
    _validate(specs)
    root = mjcf.from_path(str(PLATFORM_XML))
    arm = _robot()
    root.find("site", "robot_mount").attach(arm)
    gripper_base = arm.find("body", f"gripper/{robot.GRIPPER_BASE_BODY}")
    for spec in specs:
        model = objects.FACTORIES[spec.kind](spec.name, spec.size, spec.mass, spec.rgba)
        base = area_position(spec.area) + np.array([*spec.offset, DROP_CLEARANCE])
        quat = [math.cos(spec.yaw / 2), 0.0, 0.0, math.sin(spec.yaw / 2)]
        frame = root.worldbody.attach(model)
        frame.pos = base
        frame.quat = quat
        frame.add("freejoint", name=f"{spec.name}_freejoint")
        root.equality.add(
            "weld",
            name=f"{spec.name}{GRASP_WELD_SUFFIX}",
            body1=gripper_base,
            body2=frame,
            active=False,
            solref=GRASP_WELD_SOLREF,
        )
        if spec.particles is not None:
            cavity = objects.cavity(spec.kind, spec.size)
            local = pack(cavity, spec.particles.count, spec.particles.radius)
            c, s = math.cos(spec.yaw), math.sin(spec.yaw)
            rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            add_particles(root, spec.name, spec.particles, local @ rotation.T + base)
    add_home_key(root)
    return root


def add_home_key(root: mjcf.RootElement) -> None:
    """(Re)write the ``home`` keyframe; its qpos layout is read from a first compilation.

    Any keyframe already in ``root`` is removed first, so a scene whose bodies changed after
    it was composed (:mod:`skillkg_env.sim.world_models`) gets a key of the right size.
    """
    for key in root.find_all("key"):
        key.remove()
    model = compile_scene(root)
    index = robot.RobotIndex.from_model(model)
    qpos = model.qpos0.copy()
    qpos[index.qpos_adr] = robot.HOME_QPOS
    ctrl = np.zeros(model.nu)
    ctrl[index.actuator_ids] = robot.HOME_QPOS
    ctrl[index.gripper_actuator_id] = robot.GRIPPER_OPEN
    root.keyframe.add("key", name="home", qpos=qpos, ctrl=ctrl)


def compile_scene(root: mjcf.RootElement) -> mujoco.MjModel:
    """Compile a scene root into a :class:`mujoco.MjModel`.

    Objects and particles (every tree allowed to sleep) are marked to start asleep, so a fresh
    or reset state needs no settling: they stay exactly where they were placed until something
    awake touches them. (MuJoCo decides this in the default configuration, in which the arm is
    stretched off the table; attachment frames cannot carry the ``sleep`` attribute, hence the
    policy is set on the compiled model.)
    """
    model = mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    allowed = model.tree_sleep_policy == mujoco.mjtSleepPolicy.mjSLEEP_AUTO_ALLOWED
    model.tree_sleep_policy[allowed] = mujoco.mjtSleepPolicy.mjSLEEP_INIT
    return model


def make_scene(
    specs: Sequence[ObjectSpec] = (),
) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """Build, compile and reset a scene to its ``home`` keyframe.

    Returns:
        The model and a data at ``home`` (after :func:`mujoco.mj_forward`).
    """
    model = compile_scene(build_scene(specs))
    data = mujoco.MjData(model)
    reset_home(model, data)
    return model, data


def reset_home(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """Reset ``data`` to the ``home`` keyframe and recompute derived quantities."""
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)


def particle_body_ids(model: mujoco.MjModel, owner: str | None = None) -> np.ndarray:
    """Ids of particle bodies (all, or those that started in ``owner``)."""
    prefix = f"{owner}{PARTICLE_TAG}" if owner is not None else None
    ids = []
    for body in range(model.nbody):
        name = model.body(body).name
        if PARTICLE_TAG in name and (prefix is None or name.startswith(prefix)):
            ids.append(body)
    return np.array(ids, dtype=int)


def object_body_id(model: mujoco.MjModel, name: str) -> int:
    """Id of an object's free body (the attachment frame ``<name>/``)."""
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{name}/")
    if body < 0:
        raise KeyError(f"no object named {name!r} in the scene")
    return body


def grasp_weld_id(model: mujoco.MjModel, name: str) -> int:
    """Id of the (initially inactive) weld that can hold object ``name`` in the gripper."""
    weld = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, f"{name}{GRASP_WELD_SUFFIX}")
    if weld < 0:
        raise KeyError(f"no grasp weld for an object named {name!r} in the scene")
    return weld


def engage_grasp_weld(model: mujoco.MjModel, data: mujoco.MjData, name: str) -> None:
    """Weld object ``name`` to the gripper base at their current relative pose.

    The grasp abstraction: call it once the gripper has physically closed on the object;
    the weld then carries the object (and whatever rests in it) rigidly with the gripper.
    Writes the relative pose into ``model.eq_data`` (so it is per model, not per data).
    """
    weld = grasp_weld_id(model, name)
    b1, b2 = model.eq_obj1id[weld], model.eq_obj2id[weld]
    r1 = data.xmat[b1].reshape(3, 3)
    rel_pos = r1.T @ (data.xpos[b2] - data.xpos[b1])
    rel_quat = np.empty(4)
    neg = np.empty(4)
    mujoco.mju_negQuat(neg, data.xquat[b1])
    mujoco.mju_mulQuat(rel_quat, neg, data.xquat[b2])
    eq = model.eq_data[weld]
    eq[0:3] = 0.0  # anchor: body2's origin
    eq[3:6] = rel_pos  # anchor in body1's frame
    eq[6:10] = rel_quat  # body2 orientation relative to body1
    eq[10] = 1.0  # torque scale
    eq[11] = 0.0  # an explicit relative pose (mj_setConst must not recompute it)
    data.eq_active[weld] = 1


def release_grasp_weld(model: mujoco.MjModel, data: mujoco.MjData, name: str) -> None:
    """Deactivate the grasp weld of object ``name``."""
    data.eq_active[grasp_weld_id(model, name)] = 0

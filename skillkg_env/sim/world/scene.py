"""Scene composition: the platform, the UR5 + gripper, and the objects at their areas.

:func:`build_scene` returns a :class:`dm_control.mjcf.RootElement` (the platform of
``assets/platform.xml`` with the robot and one free body per object attached, particles
inside their containers, and a ``home`` keyframe); :func:`compile_scene` turns it into a
:class:`mujoco.MjModel`. Elements are named as :mod:`skillkg_env.sim.naming` says; the areas'
sites by their own names.

Each object attached (:func:`attach_object`) also gets its inactive grasp weld from the gripper
base (:mod:`skillkg_env.sim.world.welds`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import mujoco
import numpy as np
from dm_control import mjcf

from kg.makedrink.containers import DEFAULT_CONTAINERS, Container
from skillkg_env.sim.frames import yaw_quat, yaw_rotation
from skillkg_env.sim.naming import GRIPPER_PREFIX, PARTICLE_TAG, object_frame
from skillkg_env.sim.robot import model as robot
from skillkg_env.sim.world import objects
from skillkg_env.sim.world.cavities import cavity
from skillkg_env.sim.world.packages import package
from skillkg_env.sim.world.particles import ParticleSpec, add_particles, pack
from skillkg_env.sim.world.welds import add_grasp_weld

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

#: An object's placement on its area: offset (x, y) from the area's centre, m, and yaw, rad.
Placement = tuple[tuple[float, float], float]


@dataclass(frozen=True)
class ObjectSpec:
    """One object of a scene.

    Attributes:
        name: Unique name; its elements are named ``<name>/...``.
        kind: A tool (``cup``, ``kettle``, ``spoon``), a package's container body
            (``cylinder``, ``box``, ``bag``) with ``container`` given, or the key of a packaged
            catalogue's packaging (``jar``, ``can``, ...: :func:`resolve_spec` gives it that
            packaging's default container model).
        size: Extents (x, y, z) in m, as the catalogue gives them (see
            :mod:`skillkg_env.sim.world.objects`; round objects: diameter, diameter, height).
        mass: Mass of the empty object, kg.
        rgba: Colour.
        area: One of :data:`AREAS`.
        particles: Contents (a liquid or powder), or None when empty.
        offset: Position of the object's base centre relative to the area centre, x y in m.
        yaw: Rotation about the vertical, rad (0: the object's +x along world +x).
        container: A package's container model (:mod:`skillkg_env.sim.world.packages`);
            ``None`` for a tool.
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
    container: Container | None = None


def area_position(area: str) -> np.ndarray:
    """World position of an area's centre on the table surface, shape (3,), m."""
    if area not in AREAS:
        raise ValueError(f"unknown area {area!r}; choose one of {list(AREAS)}")
    x, y = AREAS[area]
    return np.array([x, y, TABLE_TOP_Z])


def spawn_position(area: str, offset: tuple[float, float]) -> np.ndarray:
    """Where an object's base frame starts, m: ``offset`` (x y, m) from the area's centre.

    It starts :data:`DROP_CLEARANCE` above the table.
    """
    return area_position(area) + np.array([*offset, DROP_CLEARANCE])


def attach_object(
    root: mjcf.RootElement, model: mjcf.RootElement, name: str, pos: np.ndarray, yaw: float
) -> mjcf.Element:
    """Attach an object's model as a free body at ``pos`` turned by ``yaw``, with its grasp weld.

    Returns:
        The attachment frame (the object's free body).
    """
    frame = root.worldbody.attach(model)
    frame.pos = pos
    frame.quat = yaw_quat(yaw)
    frame.add("freejoint", name=f"{name}_freejoint")
    gripper_base = root.find("body", f"{GRIPPER_PREFIX}{robot.GRIPPER_BASE_BODY}")
    add_grasp_weld(root, name, gripper_base, frame)
    return frame


def resolve_spec(spec: ObjectSpec) -> ObjectSpec:
    """``spec`` with a packaging key as its kind turned into that packaging's container model.

    A kind that is the key of a packaged catalogue's packaging
    (:data:`~kg.makedrink.containers.DEFAULT_CONTAINERS`) and no container given stands for
    that packaging's default model; any other spec is returned as it is.
    """
    if spec.container is None and spec.kind in DEFAULT_CONTAINERS:
        container = DEFAULT_CONTAINERS[spec.kind]
        return replace(spec, kind=container.body, container=container)
    return spec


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
        if spec.container is None and spec.kind not in objects.FACTORIES:
            raise ValueError(
                f"object {spec.name!r}: unknown kind {spec.kind!r}; choose one of "
                f"{sorted(objects.FACTORIES)}, a packaging of {sorted(DEFAULT_CONTAINERS)}, "
                "or give a package's container model"
            )
        if spec.container is not None and spec.kind != spec.container.body:
            raise ValueError(
                f"object {spec.name!r}: a package's kind is its container body "
                f"{spec.container.body!r}, got {spec.kind!r}"
            )
        area_position(spec.area)
        if spec.particles is not None and cavity(spec.kind, spec.size, spec.container) is None:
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
    specs = [resolve_spec(spec) for spec in specs]
    _validate(specs)
    root = mjcf.from_path(str(PLATFORM_XML))
    arm = _robot()
    root.find("site", "robot_mount").attach(arm)
    for spec in specs:
        if spec.container is not None:
            model = package(spec.name, spec.size, spec.mass, spec.rgba, spec.container)
        else:
            model = objects.FACTORIES[spec.kind](spec.name, spec.size, spec.mass, spec.rgba)
        base = spawn_position(spec.area, spec.offset)
        attach_object(root, model, spec.name, base, spec.yaw)
        if spec.particles is not None:
            space = cavity(spec.kind, spec.size, spec.container)
            local = pack(space, spec.particles.count, spec.particles.radius)
            rotation = yaw_rotation(spec.yaw)
            add_particles(root, spec.name, spec.particles, local @ rotation.T + base)
    add_home_key(root)
    return root


def add_home_key(root: mjcf.RootElement) -> None:
    """(Re)write the ``home`` keyframe; its qpos layout is read from a first compilation.

    Any keyframe already in ``root`` is removed first, so a scene whose bodies changed after
    it was composed (:mod:`skillkg_env.sim.world.models`) gets a key of the right size.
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


def particle_body_ids(model: mujoco.MjModel, prefix: str | None = None) -> np.ndarray:
    """Ids of particle bodies: all, or those named ``<prefix>_particle_<i>``.

    ``prefix`` is the owner's name for particles added by :func:`build_scene`, a particle
    group's :attr:`~skillkg_env.sim.world.layout.ParticleGroup.prefix` in a world.
    """
    start = None if prefix is None else f"{prefix}{PARTICLE_TAG}"
    ids = []
    for body in range(model.nbody):
        name = model.body(body).name
        if PARTICLE_TAG in name and (start is None or name.startswith(start)):
            ids.append(body)
    return np.array(ids, dtype=int)


def object_body_id(model: mujoco.MjModel, name: str) -> int:
    """Id of an object's free body (the attachment frame ``<name>/``)."""
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, object_frame(name))
    if body < 0:
        raise KeyError(f"no object named {name!r} in the scene")
    return body

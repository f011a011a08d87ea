"""Scene composition, object factory and particles."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from kg.makedrink.containers import DEFAULT_CONTAINERS
from skillkg_env.sim import ObjectSpec, ParticleSpec, build_scene, make_scene
from skillkg_env.sim.robot import model as robot
from skillkg_env.sim.world import objects, scene, welds
from skillkg_env.sim.world.cavities import cavity, in_cavity
from skillkg_env.sim.world.particles import pack
from skillkg_env.sim.world.scene import object_body_id, particle_body_ids
from tests.skillkg_env.sim.helpers import (
    CUP,
    MAKE_DRINK,
    WATER,
    step_seconds,
    unnamed_elements,
    warnings,
    without_sleep,
)

SIZES = {  # (x, y, z) m, as in the make-drink catalogue
    "cup": (0.075, 0.075, 0.095),
    "kettle": (0.07, 0.07, 0.16),
    "spoon": (0.14, 0.03, 0.012),
    "jar": (0.075, 0.075, 0.11),
    "tin": (0.08, 0.08, 0.1),
    "sachet": (0.05, 0.02, 0.11),
    "tea_bag": (0.05, 0.06, 0.008),
    "can": (0.066, 0.066, 0.115),
    "bottle": (0.065, 0.065, 0.2),
    "carton": (0.07, 0.07, 0.17),
}
COLOUR = (0.6, 0.4, 0.3, 1.0)


def contents(kind: str) -> ParticleSpec | None:
    if kind in ("tea_bag", "spoon"):
        return None
    return ParticleSpec(8, 0.005, COLOUR, "liquid" if kind in ("kettle", "bottle") else "powder")


def inside(model: mujoco.MjModel, data: mujoco.MjData, spec: ObjectSpec, owner: str) -> int:
    """Number of ``owner``'s particles inside ``spec``'s cavity."""
    body = object_body_id(model, spec.name)
    points = data.xpos[particle_body_ids(model, owner)]
    resolved = scene.resolve_spec(spec)
    space = cavity(resolved.kind, resolved.size, resolved.container)
    return int(in_cavity(points, data.xpos[body], data.xmat[body], space).sum())


def test_factories_cover_tools_and_packaging():
    assert set(objects.FACTORIES) == set(objects.TOOLS)
    assert set(SIZES) == set(objects.TOOLS) | set(DEFAULT_CONTAINERS)


@pytest.mark.parametrize("kind", sorted(SIZES))
def test_every_kind_compiles_settles_and_is_named(kind):
    spec = ObjectSpec("thing", kind, SIZES[kind], 0.2, COLOUR, "production_area", contents(kind))
    model, data = make_scene([spec])
    without_sleep(model, data)
    body = object_body_id(model, "thing")
    assert model.body_subtreemass[body] == pytest.approx(0.2)
    start = data.xpos[body].copy()
    step_seconds(model, data, 1.0)
    assert warnings(data) == {}
    assert unnamed_elements(model) == []
    assert np.linalg.norm(data.xpos[body] - start) < 0.01  # rests where it was placed
    for site in ("grasp",) + (("mouth", "cavity") if kind != "tea_bag" else ()):
        assert model.site(f"thing/{site}").id >= 0
    if spec.particles is not None:
        assert inside(model, data, spec, "thing") == spec.particles.count


def test_make_drink_scene_steps_without_warnings(fresh_drink_scene):
    model, data = fresh_drink_scene
    without_sleep(model, data)
    step_seconds(model, data, 1.0)
    assert warnings(data) == {}
    assert unnamed_elements(model) == []
    for area in scene.AREAS:
        np.testing.assert_allclose(data.site(area).xpos, scene.area_position(area), atol=1e-9)
    for spec in MAKE_DRINK:  # every object stands on its area
        body = object_body_id(model, spec.name)
        offset = data.xpos[body][:2] - scene.area_position(spec.area)[:2]
        assert np.linalg.norm(offset) < 0.01
        assert data.xpos[body][2] == pytest.approx(scene.TABLE_TOP_Z, abs=0.002)
    assert len(particle_body_ids(model)) == 40
    assert len(particle_body_ids(model, "kettle")) == 20


def test_objects_and_particles_start_asleep(fresh_drink_scene):
    model, data = fresh_drink_scene
    robot_tree = model.body_treeid[model.body("ur5/shoulder_link").id]
    awake = np.flatnonzero(data.tree_asleep < 0)
    np.testing.assert_array_equal(awake, [robot_tree])
    step_seconds(model, data, 0.5)
    assert warnings(data) == {}
    np.testing.assert_array_equal(np.flatnonzero(data.tree_asleep < 0), [robot_tree])


def test_every_object_has_an_inactive_grasp_weld(drink_scene):
    model, data = drink_scene
    for spec in MAKE_DRINK:
        weld = welds.grasp_weld_id(model, spec.name)
        assert not data.eq_active[weld]
        assert model.body(model.eq_obj1id[weld]).name == "ur5/gripper/gripper_base"
        assert model.eq_obj2id[weld] == object_body_id(model, spec.name)
    with pytest.raises(KeyError, match="no grasp weld"):
        welds.grasp_weld_id(model, "teapot")


def test_home_keyframe_places_arm_and_objects():
    root = build_scene(MAKE_DRINK)
    assert root.keyframe.key[0].name == "home"
    model, data = make_scene(MAKE_DRINK)
    index = robot.RobotIndex.from_model(model)
    np.testing.assert_allclose(index.arm_qpos(data), robot.HOME_QPOS)
    np.testing.assert_allclose(data.ctrl[index.actuator_ids], robot.HOME_QPOS)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"name": "a/b"}, "without '/'"),
        ({"kind": "teapot"}, "unknown kind"),
        ({"area": "sink"}, "unknown area"),
        (
            {"kind": "tea_bag", "size": (0.05, 0.06, 0.01), "particles": ParticleSpec(3, 0.005)},
            "cannot hold particles",
        ),
        ({"particles": ParticleSpec(500, 0.008)}, "holds"),
        ({"size": (0.035,)}, "size needs 3"),
        ({"size": (0.07, 0.05, 0.09)}, "x = y"),
        ({"mass": 0.0}, "mass must be positive"),
    ],
)
def test_bad_specs_raise_clear_errors(change, message):
    fields = {**CUP.__dict__, **change}
    with pytest.raises(ValueError, match=message):
        build_scene([ObjectSpec(**fields)])


def test_duplicate_names_are_rejected():
    with pytest.raises(ValueError, match="already used"):
        build_scene([CUP, CUP])


def test_particle_spec_validates():
    with pytest.raises(ValueError, match="phase"):
        ParticleSpec(3, 0.005, phase="gas")
    with pytest.raises(ValueError, match="radius"):
        ParticleSpec(3, 0.5)
    assert ParticleSpec(1, 0.005, density=1000.0).mass == pytest.approx(5.236e-4, rel=1e-3)


def test_pack_fills_from_the_bottom_without_overlap():
    space = cavity("cup", (0.075, 0.075, 0.095))
    centres = pack(space, 30, 0.006)
    distances = np.linalg.norm(centres[:, None] - centres[None], axis=-1)
    assert distances[np.triu_indices(30, 1)].min() >= 0.012
    assert np.all(in_cavity(centres, np.zeros(3), np.eye(3), space, slack=0.0))
    assert centres[:, 2].min() == pytest.approx(objects.BOTTOM + 0.0005 + 0.006)


def test_particles_stay_in_the_cup():
    full_cup = ObjectSpec(**{**CUP.__dict__, "particles": ParticleSpec(30, 0.006, WATER)})
    model, data = make_scene([full_cup])
    without_sleep(model, data)
    step_seconds(model, data, 1.0)
    assert warnings(data) == {}
    assert inside(model, data, full_cup, "cup") == 30


def hold_tipped(model, data, name: str, angle: float, lift: np.ndarray, seconds: float) -> None:
    """Test fixture: tip a container and its particles rigidly about world x, then keep the
    container fixed there (its pose is re-imposed each step) while the particles move freely."""
    body = object_body_id(model, name)
    rotation = np.array(
        [[1, 0, 0], [0, np.cos(angle), -np.sin(angle)], [0, np.sin(angle), np.cos(angle)]]
    )
    quat = np.array([np.cos(angle / 2), np.sin(angle / 2), 0.0, 0.0])
    pivot = data.xpos[body].copy()
    for b in [body, *particle_body_ids(model, name)]:
        adr = model.jnt_qposadr[model.body_jntadr[b]]
        data.qpos[adr : adr + 3] = pivot + rotation @ (data.qpos[adr : adr + 3] - pivot) + lift
        mujoco.mju_mulQuat(data.qpos[adr + 3 : adr + 7], quat, data.qpos[adr + 3 : adr + 7].copy())
    data.qvel[:] = 0.0
    qadr = model.jnt_qposadr[model.body_jntadr[body]]
    dadr = model.jnt_dofadr[model.body_jntadr[body]]
    pose = data.qpos[qadr : qadr + 7].copy()
    for _ in range(round(seconds / model.opt.timestep)):
        data.qpos[qadr : qadr + 7] = pose
        data.qvel[dadr : dadr + 6] = 0.0
        mujoco.mj_step(model, data)


@pytest.mark.parametrize("phase", ["liquid", "powder"])
def test_tipped_container_pours_into_the_cup(phase):
    source = ObjectSpec(
        "source",
        "tin",
        (0.09, 0.09, 0.08),
        0.2,
        COLOUR,
        "material_area_1",
        particles=ParticleSpec(20, 0.006, COLOUR, phase, 1000.0 if phase == "liquid" else 400.0),
    )
    model, data = make_scene([CUP, source])
    step_seconds(model, data, 0.2)
    assert inside(model, data, source, "source") == 20
    # Mouth 3 cm above the cup's rim, tipped 120 degrees toward -y.
    angle = np.radians(120)
    base = data.xpos[object_body_id(model, "source")]
    mouth = base + np.array([0.0, -np.sin(angle), np.cos(angle)]) * 0.08
    target = scene.area_position("production_area") + np.array([0.0, 0.0, CUP.size[2] + 0.03])
    hold_tipped(model, data, "source", angle, target - mouth, 1.5)
    assert warnings(data) == {}
    assert inside(model, data, source, "source") <= 4
    assert inside(model, data, CUP, "source") >= 10


def test_front_camera_renders(drink_scene):
    model, data = drink_scene
    try:
        renderer = mujoco.Renderer(model, 120, 160)
    except mujoco.FatalError as error:  # no GL context on this machine
        pytest.skip(
            f"offscreen rendering unavailable ({error}); set MUJOCO_GL=egl and install "
            "libegl1 libgl1 (or MUJOCO_GL=osmesa with libosmesa6)"
        )
    try:
        renderer.update_scene(data, camera=scene.FRONT_CAMERA)
        image = renderer.render()
    finally:
        renderer.close()
    assert image.shape == (120, 160, 3)
    assert 20 < image.mean() < 235 and image.std() > 10  # neither blank nor saturated

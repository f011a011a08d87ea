"""Menagerie-style checks of the MJCF assets: provenance files, compile-and-step, names."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from skillkg_env.sim.robot import model as robot
from skillkg_env.sim.world import scene
from tests.skillkg_env.sim.helpers import step_seconds, unnamed_elements, warnings

ASSET_FILES = ("ur5.xml", "gripper_2f85.xml", "platform.xml", "scene.xml")


def test_assets_folder_has_provenance_and_licence():
    readme = robot.ASSETS_DIR / "README.md"
    licence = robot.ASSETS_DIR / "LICENSE"
    assert readme.is_file() and licence.is_file()
    assert "Apache License" in licence.read_text()
    text = readme.read_text()
    assert "DH parameters for calculations of kinematics and dynamics" in text
    assert "2F-85" in text


@pytest.mark.parametrize("name", ASSET_FILES)
def test_asset_compiles_steps_and_names_everything(name):
    model = mujoco.MjModel.from_xml_path(str(robot.ASSETS_DIR / name))
    data = mujoco.MjData(model)
    if model.nkey:
        mujoco.mj_resetDataKeyframe(model, data, 0)
    step_seconds(model, data, 1.0)
    assert warnings(data) == {}
    assert np.all(np.isfinite(data.qpos))
    assert unnamed_elements(model) == []


def test_platform_areas_match_scene_constants():
    model = mujoco.MjModel.from_xml_path(str(scene.PLATFORM_XML))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for area, (x, y) in scene.AREAS.items():
        np.testing.assert_allclose(data.site(area).xpos, [x, y, scene.TABLE_TOP_Z], atol=1e-9)
        marker = model.geom(f"{area}_marker")
        np.testing.assert_allclose(marker.size[:2] * 2, scene.AREA_SIZE)
        assert marker.contype[0] == 0 and marker.conaffinity[0] == 0
    assert model.camera(scene.FRONT_CAMERA).id >= 0
    assert model.opt.timestep == pytest.approx(0.002)
    np.testing.assert_allclose(data.site("robot_mount").xpos, scene.ROBOT_BASE_POS)


def test_gripper_stroke_mass_and_tcp():
    model = mujoco.MjModel.from_xml_path(str(robot.GRIPPER_XML))
    assert model.body_subtreemass[model.body("gripper_base").id] == pytest.approx(0.9)
    data = mujoco.MjData(model)
    left, right = model.geom("left_pad_geom"), model.geom("right_pad_geom")

    def gap(q: float) -> float:
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        inner = (
            data.geom_xpos[left.id][1]
            - left.size[1]
            - (data.geom_xpos[right.id][1] + right.size[1])
        )
        return float(inner)

    assert gap(robot.GRIPPER_OPEN) == pytest.approx(robot.GRIPPER_STROKE, abs=1e-9)
    assert gap(robot.GRIPPER_CLOSED) == pytest.approx(0.0, abs=1e-9)
    tcp = data.site("tcp").xpos
    assert tcp[2] == pytest.approx(data.geom_xpos[left.id][2])  # level with the pad centres


def test_gripper_closes_and_fingers_stay_coupled():
    model = mujoco.MjModel.from_xml_path(str(robot.GRIPPER_XML))
    data = mujoco.MjData(model)
    data.ctrl[0] = robot.GRIPPER_CLOSED
    step_seconds(model, data, 1.0)
    left, right = data.joint("left_finger_joint").qpos[0], data.joint("right_finger_joint").qpos[0]
    assert left == pytest.approx(robot.GRIPPER_CLOSED, abs=2e-3)
    assert right == pytest.approx(left, abs=1e-3)


def test_areas_match_the_make_drink_catalogue():
    catalogue = pytest.importorskip("kg.makedrink.catalogue").load_catalogue()
    for area, position in scene.AREAS.items():
        properties = catalogue.scene[f"{area}.l"].properties
        np.testing.assert_allclose(position, properties["position"])
        np.testing.assert_allclose(scene.AREA_SIZE, properties["size"])

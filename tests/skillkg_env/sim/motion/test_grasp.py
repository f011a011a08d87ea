"""The grasp weld holds only what the pads could hold by friction, over a real contact patch."""

from __future__ import annotations

import numpy as np
import pytest

from kg.makedrink import load_catalogue
from skillkg_env.sim.motion.contacts import Allowed
from skillkg_env.sim.motion.errors import PrimitiveError
from skillkg_env.sim.motion.robot import Robot
from skillkg_env.sim.naming import GRIPPER_PREFIX
from skillkg_env.sim.primitives.carry import APPROACH_HEIGHT, pick
from skillkg_env.sim.primitives.geometry import grasps
from skillkg_env.sim.robot.model import PAD_GEOMS
from skillkg_env.sim.world import NOMINAL, build_world
from skillkg_env.sim.world.welds import MIN_PATCH_AREA, GraspLimit, Patch

EDGE = 0.002  # m, how far the pads' lowest edge is sent below the cup's rim in the edge grasp
STILL = 1e3  # N s/m (N m s/rad), damping that keeps the cup still while the pads close


@pytest.fixture(scope="module")
def catalogue():
    return load_catalogue()


def test_the_limit_combines_force_and_torque_as_an_ellipsoid() -> None:
    patch = Patch(area=4e-4, twist_radius=0.005, half_width=0.01, half_height=0.01)
    limit = GraspLimit(friction=1.0, normal=(5.0, 5.0), patches=(patch, patch), width=0.04)
    assert limit.force == pytest.approx(10.0)  # mu (N_left + N_right)
    assert limit.twist == pytest.approx(0.05)  # mu sum N r
    assert limit.load(np.array([6.0, 0.0, 8.0]), np.zeros(3)) == pytest.approx(1.0)
    assert limit.load(np.array([0.0, 0.0, 5.0]), np.array([0.0, 0.025, 0.0])) == pytest.approx(
        np.sqrt(0.5)
    )
    assert limit.load(np.zeros(3), np.array([limit.tilt(0), 0.0, 0.0])) == pytest.approx(1.0)


def test_a_normal_grasp_holds_the_kettle_well_within_its_limit(catalogue) -> None:
    world = build_world(catalogue, "Make_Coffee_a", seed=0, randomization=NOMINAL)
    robot = Robot(world)
    pick(robot, "kettle")
    assert robot.holding() == "kettle"
    assert all(p.area >= MIN_PATCH_AREA for p in robot.limit.patches)
    assert 0.0 < robot.peak_load["kettle"] < 1.0


def test_a_load_beyond_the_pads_friction_slips_out_of_the_grasp(catalogue) -> None:
    world = build_world(catalogue, "Make_Coffee_a", seed=0, randomization=NOMINAL)
    model = world.model
    root = world.body("kettle")
    parts = [b for b in range(model.nbody) if model.body_rootid[b] == root]
    model.body_mass[parts] *= 40  # a kettle of 32 kg: more than the pads' friction can lift
    model.body_inertia[parts] *= 40
    robot = Robot(world)
    with pytest.raises(PrimitiveError, match=r"dropped: kettle slipped out of the grasp while"):
        pick(robot, "kettle")
    assert robot.holding() is None
    assert not world.data.eq_active[model.equality("kettle_grasp_weld").id]


def test_a_grasp_on_the_pads_edge_does_not_engage(catalogue) -> None:
    world = build_world(catalogue, "Stir_Milk_a", seed=0, randomization=NOMINAL)
    model, data = world.model, world.data
    # held still, so that the closing pads cannot tip the light cup into a fuller grasp
    dofs = model.jnt_dofadr[model.body_jntadr[world.body("cup")]]
    model.dof_damping[dofs : dofs + 6] = STILL
    robot = Robot(world)
    grasp = grasps(world, "cup")[0]
    above = grasp.point + grasp.retreat * APPROACH_HEIGHT
    robot.move_to(above, grasp.quat, "approaching cup")
    pad = model.geom(GRIPPER_PREFIX + PAD_GEOMS[0]).id
    rotation = data.geom_xmat[pad].reshape(3, 3)
    bottom = data.geom_xpos[pad][2] - np.abs(rotation[2]) @ model.geom_size[pad]
    tcp_z = world.index.tcp_pose(data)[0][2]
    rim = world.pose("cup")[0][2] + world.objects["cup"].size[2]
    target = grasp.point.copy()
    target[2] = rim - EDGE + (tcp_z - bottom)  # the pads' lowest 2 mm beside the rim
    robot.move_line(target, grasp.quat, "reaching the cup's rim", allowed=Allowed(touch=("cup",)))
    with pytest.raises(PrimitiveError, match=r"grasp_failed: cup: .*less than the \d+ mm\^2"):
        robot.grasp("cup")
    assert robot.holding() is None

"""The goal trace records what the physics did: the spoon's turns inside the cup."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from kg.makedrink import load_catalogue
from skillkg_env.sim import goals
from skillkg_env.sim.world import NOMINAL, build_world


@pytest.fixture(scope="module")
def catalogue():
    return load_catalogue()


def test_trace_counts_turns_of_the_spoon_inside_the_cup(catalogue):
    world = build_world(catalogue, "Stir_Milk_a", seed=0, randomization=NOMINAL)
    trace = goals.Trace(world)
    model, data = world.model, world.data
    adr = model.jnt_qposadr[model.body_jntadr[world.body("spoon")]]
    centre = world.site("cup/mouth") - np.array([0.0, 0.0, 0.05])
    for k in range(goals.SAMPLE_EVERY * 60):  # 3 turns of a 1 cm circle, teleported here
        angle = 2 * math.pi * 3 * k / (goals.SAMPLE_EVERY * 60)
        data.qpos[adr : adr + 3] = centre + 0.01 * np.array([math.cos(angle), math.sin(angle), 0])
        mujoco.mj_kinematics(model, data)
        trace(model, data)
    assert trace.stir_turns == pytest.approx(3.0, abs=0.1)

"""Throughput of the simulation (slow: timing on a shared machine; run with -m slow)."""

from __future__ import annotations

import time

import mujoco
import numpy as np
import pytest

from skillkg_env.sim import IKSolver, make_scene, time_parameterize, top_down_quat, track
from skillkg_env.sim.robot.model import HOME_QPOS, RobotIndex
from tests.skillkg_env.sim.helpers import MAKE_DRINK

pytestmark = pytest.mark.slow


def cpu_steps_per_second(model: mujoco.MjModel, data: mujoco.MjData, n: int = 2000) -> float:
    start = time.process_time()
    for _ in range(n):
        mujoco.mj_step(model, data)
    return n / (time.process_time() - start)


def test_resting_make_drink_scene_steps_faster_than_10k_per_second():
    model, data = make_scene(MAKE_DRINK)
    for _ in range(300):  # objects and particles settle and fall asleep
        mujoco.mj_step(model, data)
    assert cpu_steps_per_second(model, data) > 10_000


def test_tracking_runs_faster_than_10k_steps_per_second():
    model, data = make_scene(MAKE_DRINK)
    index = RobotIndex.from_model(model)
    goal = IKSolver(model, index).solve(np.array([0.45, 0.2, 1.0]), top_down_quat(), data=data)
    trajectory = time_parameterize([HOME_QPOS, goal.qpos, HOME_QPOS])
    start = time.process_time()
    result = track(model, data, trajectory, index=index)
    assert result.steps / (time.process_time() - start) > 10_000

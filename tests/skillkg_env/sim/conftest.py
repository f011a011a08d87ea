"""Shared scenes for the simulation tests."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported: offscreen rendering

import mujoco
import pytest

from skillkg_env.sim import make_scene
from tests.skillkg_env.sim.helpers import MAKE_DRINK


@pytest.fixture(scope="module")
def drink_scene() -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The make-drink layout: cup, coffee jar (powder), kettle (water), spoon; at home."""
    return make_scene(MAKE_DRINK)


@pytest.fixture()
def fresh_drink_scene() -> tuple[mujoco.MjModel, mujoco.MjData]:
    """A private copy of the make-drink scene for tests that step it."""
    return make_scene(MAKE_DRINK)

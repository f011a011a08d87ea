"""Fixtures shared by the benchmark tests."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def physics_report() -> dict:
    """A small physical skill-transfer run: pattern, one seed, two trials of Stir_Milk_d."""
    from benchmarks.skill_transfer.physics import PhysicsConfig, run_physics

    config = PhysicsConfig(
        agents=("pattern",), seeds=1, trials=2, workers=1, tasks=("Stir_Milk_d",)
    )
    return run_physics(config, progress=lambda _: None)

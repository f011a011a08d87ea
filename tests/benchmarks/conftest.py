"""Fixtures shared by the benchmark tests."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def physics_report() -> dict:
    """A small physical skill-transfer run on the process pool (2 workers): pattern, one seed,
    two trials of Stir_Milk_d."""
    from benchmarks.skill_transfer.physics import PhysicsConfig, run_physics

    config = PhysicsConfig(
        agents=("pattern",), seeds=1, trials=2, workers=2, tasks=("Stir_Milk_d",)
    )
    return run_physics(config, progress=lambda _: None)


@pytest.fixture(scope="session")
def ray_session():
    """A local Ray with 2 CPUs on 127.0.0.1, shared by the Ray tests (Ray is a dev extra)."""
    import os

    if not os.environ.get("CI"):
        pytest.importorskip("ray")
    import ray

    os.environ.setdefault("RAY_DISABLE_USAGE_STATS", "1")
    ray.init(
        address="local",
        num_cpus=2,
        include_dashboard=False,
        log_to_driver=False,
        object_store_memory=100 * 2**20,
        _node_ip_address="127.0.0.1",
    )
    yield ray
    ray.shutdown()

"""Project-wide test configuration.

The published SkillKG files are read from ``SKILLKG_DATA`` (a dataset root) or, by default,
from ``../shared/datasets/skillkg`` beside the repository; they are never copied into it.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

#: Fixtures of the Neo4j test server (``neo4j_settings``, ``neo4j_driver``) for every package.
pytest_plugins = ["tests.neo4j_fixtures", "tests.sparql_fixtures"]

REPO_ROOT = Path(__file__).resolve().parents[1]
DEFAULT_DATA_ROOT = REPO_ROOT.parent / "shared" / "datasets" / "skillkg"


def skillkg_data_root() -> Path:
    """The SkillKG dataset root used by the tests."""
    return Path(os.environ.get("SKILLKG_DATA", DEFAULT_DATA_ROOT))


@pytest.fixture(scope="session")
def skillkg_root() -> Path:
    """The SkillKG dataset root; fails (in CI) or skips (locally) when it is missing."""
    root = skillkg_data_root()
    if not (root / "SkillKG-meta" / "gt2id.txt").is_file():
        message = f"SkillKG data not found at {root}; set SKILLKG_DATA to the dataset root"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    return root


@pytest.fixture
def one_thread():
    """Small tensor work is fastest on one thread (the embedding tests use it)."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)

"""Shared fixtures of the environment tests."""

from __future__ import annotations

import gymnasium as gym
import pytest

import skillkg_env  # noqa: F401 - registers the ids
from kg.makedrink import Catalogue, load_catalogue

#: Every registered SkillKG id (the conformance tests run over all of them).
ENV_IDS: tuple[str, ...] = tuple(sorted(i for i in gym.registry if i.startswith("SkillKG/")))
TEMPLATE_IDS: tuple[str, ...] = tuple(i for i in ENV_IDS if "Primitives" not in i)
PRIMITIVE_ID = "SkillKG/MakeDrinkPrimitives-v0"


@pytest.fixture(scope="session")
def catalogue() -> Catalogue:
    """The packaged make-drink catalogue."""
    return load_catalogue()

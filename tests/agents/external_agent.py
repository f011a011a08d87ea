"""Agent classes defined outside the registry, loaded as ``tests.agents.external_agent:Name``."""

from __future__ import annotations

from collections.abc import Sequence

from agents.base import Agent
from kg.store import KnowledgeBase


class CategoryAgent(Agent):
    """Prefers priors of the test task's category (``Pour``, ``Stir``, ``Make``)."""

    name = "category"
    version = "1.2.3"

    def __init__(self, seed: int = 0) -> None:
        self.seed = seed
        self.fitted = False

    def fit(self, kb: KnowledgeBase) -> CategoryAgent:
        self.fitted = True
        return self

    def scores(self, kb: KnowledgeBase, task: str, priors: Sequence[str]) -> list[float]:
        category = task.split("_")[0]
        return [float(prior.split("_")[0] == category) for prior in priors]


class DuckAgent:
    """Not an :class:`Agent` subclass, but has ``fit`` and ``choose``: always the first prior."""

    def __init__(self, seed: int = 0) -> None:
        self.seed = seed

    def fit(self, kb: KnowledgeBase) -> DuckAgent:
        return self

    def choose(self, kb: KnowledgeBase, task: str, priors: Sequence[str]) -> str:
        return priors[0]


class NoChoose:
    """Lacks ``choose``: rejected."""

    def fit(self, kb: KnowledgeBase) -> NoChoose:
        return self


class NoSeed(Agent):
    """Takes no ``seed``: rejected when the benchmark passes one."""

    def __init__(self) -> None:
        pass

    def fit(self, kb: KnowledgeBase) -> NoSeed:
        return self

    def scores(self, kb: KnowledgeBase, task: str, priors: Sequence[str]) -> list[float]:
        return [0.0] * len(priors)


not_a_class = 42

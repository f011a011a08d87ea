"""Pattern matching: the paper's first skill-transfer baseline.

The prior whose task node is nearest to the new task's node by shortest path in the knowledge
graph (edges followed in both directions) is chosen. Ties go to the prior listed first, so the
choice is deterministic; a prior with no path to the task scores ``-inf``.
"""

from __future__ import annotations

from collections.abc import Sequence

from agents.base import Agent
from kg.store import KnowledgeBase


class PatternMatchingAgent(Agent):
    """Choose the prior template nearest to the new task by shortest-path length.

    Example:
        >>> from kg.makedrink import build_make_drink_kb
        >>> kb = build_make_drink_kb()
        >>> agent = PatternMatchingAgent().fit(kb)
        >>> agent.choose(kb, "Pour_Coffee_e.t", ["Pour_Soda_a.t", "Make_Coffee_a.t"])
        'Pour_Soda_a.t'
    """

    name = "pattern"

    def __init__(self, seed: int = 0) -> None:
        """Create the agent.

        Args:
            seed: Accepted for the registry's uniform interface; the agent is deterministic.
        """
        self.seed = seed

    def fit(self, kb: KnowledgeBase) -> PatternMatchingAgent:
        """Nothing to learn: the agent queries the graph at choice time."""
        return self

    def scores(self, kb: KnowledgeBase, task: str, priors: Sequence[str]) -> list[float]:
        """Negative shortest-path length from ``task`` to each prior (``-inf``: no path)."""
        values = []
        for prior in priors:
            length = kb.shortest_path_length(task, prior)
            values.append(float("-inf") if length is None else -float(length))
        return values

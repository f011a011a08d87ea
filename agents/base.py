"""The agent interface: choose which prior template to transfer to a new task.

An agent is fitted on a knowledge base. Given a new task (a task node of the knowledge base,
possibly never seen in a template) and the list of prior templates, it chooses one prior;
the knowledge base then transfers that prior's action sequence to the new task's objects
(:func:`kg.transfer.transfer`). Judging the choices (skill transfer) lives in ``benchmarks``.

The embedding agents' models also score triples ``(h, r, t)``: they implement
:class:`kg.evaluation.scorers.LinkScorer`, which the link-prediction benchmark ranks.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

from kg.store import KnowledgeBase


class Agent(ABC):
    """Chooses a prior template for a new task.

    Subclasses set :attr:`name` and implement :meth:`fit` and :meth:`scores`; :meth:`choose`
    takes the best-scoring prior, breaking ties by the order of ``priors``.
    """

    #: Registry name of the agent (``pattern``, ``transe``, ...).
    name: str = "agent"

    @abstractmethod
    def fit(self, kb: KnowledgeBase) -> Agent:
        """Learn from a knowledge base; returns ``self``."""

    @abstractmethod
    def scores(self, kb: KnowledgeBase, task: str, priors: Sequence[str]) -> list[float]:
        """Score each prior template for ``task``; higher is better.

        Args:
            kb: The knowledge base the agent was fitted on (or one extending it).
            task: The new task node.
            priors: Candidate prior templates.

        Returns:
            One score per prior, in the order of ``priors``.
        """

    def choose(self, kb: KnowledgeBase, task: str, priors: Sequence[str]) -> str:
        """Return the prior template to transfer to ``task`` (ties: the first in ``priors``).

        Raises:
            ValueError: If ``priors`` is empty.
        """
        if not priors:
            raise ValueError(f"no prior templates to choose from for {task!r}")
        values = self.scores(kb, task, priors)
        if len(values) != len(priors):
            raise ValueError(f"{self.name}: {len(values)} scores for {len(priors)} priors")
        best = max(range(len(priors)), key=lambda i: (values[i], -i))
        return priors[best]

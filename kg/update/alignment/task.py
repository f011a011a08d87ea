"""An entity-alignment task: a graph, the names to align, the names they may align to.

Both benchmarks (the hand-checked gold set and the synthetic two views) and fusion build one
:class:`AlignmentTask`: the graph that LINE-BFS embeds (all triples, local and external), the
``queries`` (names string matching did not resolve), the ``candidates`` (names the knowledge
base can align them to), optionally their descriptions and, for evaluation, each query's
``target`` (``None``: no counterpart).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import torch
from torch import Tensor

from kg.errors import KGError


class AlignmentError(KGError, ValueError):
    """An alignment task or method that cannot be built or run (names the problem)."""


@dataclass(frozen=True)
class AlignmentTask:
    """What to align, over which graph.

    Attributes:
        name: A label for reports (``gold``, ``synthetic``).
        triples: ``(head, relation, tail)`` of the graph the embedding is trained on; every
            query and candidate must occur in it for LINE-BFS (not for string similarity).
        queries: Names to align, in a fixed order.
        candidates: Names they may align to (a query is never aligned to itself).
        targets: The counterpart of each query, ``None`` for none (empty: unknown).
        labels: The text compared by string similarity, per name (default: the name).
        descriptions: Free text about a name (a knowledge base's description or abstract),
            used by the knowledge aligner; names without one have none.
    """

    name: str
    triples: tuple[tuple[str, str, str], ...]
    queries: tuple[str, ...]
    candidates: tuple[str, ...]
    targets: tuple[str | None, ...] = ()
    labels: dict[str, str] = field(default_factory=dict)
    descriptions: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.queries or not self.candidates:
            raise AlignmentError(f"task {self.name!r}: no queries or no candidates")
        if self.targets and len(self.targets) != len(self.queries):
            raise AlignmentError(
                f"task {self.name!r}: {len(self.targets)} targets for {len(self.queries)} queries"
            )
        index = set(self.candidates)
        missing = [t for t in self.targets if t is not None and t not in index]
        if missing:
            raise AlignmentError(
                f"task {self.name!r}: targets not among the candidates: {missing[:5]}"
            )

    def label(self, name: str) -> str:
        """The text string similarity compares for ``name``."""
        return self.labels.get(name, name)

    def target_index(self) -> Tensor:
        """``[Q]`` long: each query's target column in :attr:`candidates`, -1 for none."""
        col = {c: i for i, c in enumerate(self.candidates)}
        return torch.tensor([col[t] if t is not None else -1 for t in self.targets])

    def self_mask(self) -> Tensor:
        """``[Q, C]`` bool: True where the candidate is the query itself (never aligned)."""
        col = {c: i for i, c in enumerate(self.candidates)}
        mask = torch.zeros(len(self.queries), len(self.candidates), dtype=torch.bool)
        for i, q in enumerate(self.queries):
            if q in col:
                mask[i, col[q]] = True
        return mask

    def subset(self, keep: Sequence[int], name: str | None = None) -> AlignmentTask:
        """The same task restricted to the queries at ``keep`` (same graph and candidates)."""
        return AlignmentTask(
            name or self.name,
            self.triples,
            tuple(self.queries[i] for i in keep),
            self.candidates,
            tuple(self.targets[i] for i in keep) if self.targets else (),
            self.labels,
            self.descriptions,
        )


@dataclass(frozen=True)
class EncodedGraph:
    """A task's graph as ids: ``names[i]`` is node ``i``; ``edge_index`` ``[2, E]``."""

    names: tuple[str, ...]
    edge_index: Tensor
    index: dict[str, int]

    @classmethod
    def from_triples(cls, triples: Sequence[tuple[str, str, str]]) -> EncodedGraph:
        """Numbers the entities in order of first appearance (relations are not used)."""
        index: dict[str, int] = {}
        heads, tails = [], []
        for h, _, t in triples:
            heads.append(index.setdefault(h, len(index)))
            tails.append(index.setdefault(t, len(index)))
        edge_index = torch.tensor([heads, tails], dtype=torch.long)
        return cls(tuple(index), edge_index, index)

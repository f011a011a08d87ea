"""Relation-aware neighbourhood distances between entities, from their embeddings.

An entity's *relation-path neighbourhoods* are the entity sets reached from it along each
path of out-edge relations up to ``hops`` long: for ``coffee_e.o`` with ``hops=2``, ``()``
-> ``{coffee_e.o}``, ``("packaging",)`` -> ``{can.o}``, ``("packaging", "affords")`` ->
``{graspable.o, pourable.o}``, ... Two entities are compared path by path: for every path both
have, the (asymmetric) Chamfer distance from the first entity's set to the second's (each
member's distance to its nearest counterpart, averaged), then the mean over the shared paths.
Every relation path counts once, so an object is compared on each of its properties (category,
form, packaging, material and what those afford) instead of on one vector in which the most
frequent relations dominate.

Example:
    >>> import torch
    >>> from kg.makedrink import build_make_drink_kb
    >>> kb = build_make_drink_kb()
    >>> sorted(relation_paths(kb, "coffee_e.o", 2)[("packaging", "affords")])
    ['graspable.o', 'pourable.o']
    >>> chamfer(torch.eye(2), torch.eye(2)[:1])
    0.7071067690849304
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import torch
from torch import Tensor

from kg.store import KnowledgeBase

__all__ = ["Paths", "chamfer", "neighbourhood_distance", "relation_paths"]

#: Relation path -> entities reached along it (``()``: the entity itself).
Paths = dict[tuple[str, ...], frozenset[str]]


def relation_paths(kb: KnowledgeBase, entity: str, hops: int) -> Paths:
    """The entities reached from ``entity`` along every out-edge relation path up to ``hops``.

    Args:
        kb: The knowledge base.
        entity: The start entity (it must exist).
        hops: Longest path (0: the entity alone).

    Returns:
        Path -> the entities at its end; ``()`` maps to ``{entity}``.

    Raises:
        ValueError: If ``hops`` is negative.
    """
    if hops < 0:
        raise ValueError(f"hops must be >= 0, got {hops}")
    out: Paths = {(): frozenset([entity])}
    frontier: dict[tuple[str, ...], set[str]] = {(): {entity}}
    for _ in range(hops):
        reached: dict[tuple[str, ...], set[str]] = {}
        for path, members in frontier.items():
            for member in members:
                for relation, tail in kb.out_edges(member):
                    reached.setdefault((*path, relation), set()).add(tail)
        out.update((path, frozenset(members)) for path, members in reached.items())
        frontier = reached
    return out


def chamfer(a: Tensor, b: Tensor) -> float:
    """Mean distance from each row of ``a`` ``[n, d]`` to its nearest row of ``b`` ``[m, d]``."""
    return float(torch.cdist(a, b).min(dim=1).values.mean())


def neighbourhood_distance(
    paths_a: Mapping[tuple[str, ...], frozenset[str]],
    paths_b: Mapping[tuple[str, ...], frozenset[str]],
    vector: Callable[[str], Tensor | None],
) -> float | None:
    """Mean over shared relation paths of the Chamfer distance from ``a``'s set to ``b``'s.

    Args:
        paths_a: The first entity's neighbourhoods (:func:`relation_paths`).
        paths_b: The second entity's.
        vector: Entity name -> embedding ``[d]``, or ``None`` for an entity without one
            (it is left out of its set).

    Returns:
        The distance, or ``None`` when no path has embedded entities on both sides.
    """
    distances = []
    for path, members in sorted(paths_a.items()):
        if path not in paths_b:
            continue
        a = [v for v in map(vector, sorted(members)) if v is not None]
        b = [v for v in map(vector, sorted(paths_b[path])) if v is not None]
        if a and b:
            distances.append(chamfer(torch.stack(a), torch.stack(b)))
    return sum(distances) / len(distances) if distances else None

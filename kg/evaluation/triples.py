"""Validation of ``[n, 3]`` id tensors of ``(head, relation, tail)`` triples.

One check serves the evaluator (:mod:`kg.evaluation.ranking`) and training
(:func:`agents.kge.train_kge`), so a bad id reads the same wherever it is caught.
"""

from __future__ import annotations

import torch
from torch import Tensor

__all__ = ["check_triples"]


def check_triples(
    triples: Tensor,
    name: str,
    num_entities: int,
    allow_empty: bool,
    num_relations: int | None = None,
) -> Tensor:
    """Validate a ``[n, 3]`` tensor of ``(h, r, t)`` ids and return it as a CPU long tensor.

    Args:
        triples: Candidate triples (a tensor or anything ``torch.as_tensor`` accepts).
        name: Argument name used in error messages.
        num_entities: Entity ids must lie in ``[0, num_entities)``.
        allow_empty: Whether ``n == 0`` is accepted.
        num_relations: Relation ids must lie in ``[0, num_relations)``; ``None``: only
            negative relation ids are rejected.

    Returns:
        The triples as a contiguous ``torch.long`` CPU tensor.

    Raises:
        ValueError: On a wrong shape, a non-integer dtype, no triples or an id out of range.
    """
    triples = torch.as_tensor(triples)
    if triples.dim() != 2 or triples.shape[1] != 3:
        raise ValueError(f"{name} must have shape [n, 3] (h, r, t), got {tuple(triples.shape)}")
    if triples.dtype.is_floating_point or triples.dtype.is_complex or triples.dtype == torch.bool:
        raise ValueError(f"{name} must hold integer ids, got dtype {triples.dtype}")
    if triples.shape[0] == 0 and not allow_empty:
        raise ValueError(f"{name} is empty: it holds no triples")
    triples = triples.to(device="cpu", dtype=torch.long).contiguous()
    if not triples.numel():
        return triples
    columns = ((0, "head", num_entities, "num_entities"), (1, "relation", num_relations,
               "num_relations"), (2, "tail", num_entities, "num_entities"))  # fmt: skip
    for col, what, bound, label in columns:
        bad = triples[:, col] < 0
        if bound is not None:
            bad |= triples[:, col] >= bound
        if bool(bad.any()):
            i = int(bad.nonzero()[0, 0])
            where = f"{name}[{i}] has {what} id {int(triples[i, col])}"
            if bound is None:
                raise ValueError(f"{where}: relation ids must be >= 0")
            raise ValueError(
                f"{where} out of range [0, {bound}) ({label}={bound}); {int(bad.sum())} such row(s)"
            )
    return triples

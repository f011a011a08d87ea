"""Validation of ``[n, 3]`` id tensors of ``(head, relation, tail)`` triples."""

from __future__ import annotations

import torch
from torch import Tensor


def check_triples(triples: Tensor, name: str, num_entities: int, allow_empty: bool) -> Tensor:
    """Validate a ``[n, 3]`` tensor of ``(h, r, t)`` ids and return it as a CPU long tensor.

    Args:
        triples: Candidate triples (a tensor or anything ``torch.as_tensor`` accepts).
        name: Argument name used in error messages.
        num_entities: Entity ids must lie in ``[0, num_entities)``.
        allow_empty: Whether ``n == 0`` is accepted.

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
        raise ValueError(f"{name} is empty: there is nothing to evaluate")
    triples = triples.to(device="cpu", dtype=torch.long).contiguous()
    if triples.numel():
        for col, what, bound in ((0, "head", num_entities), (2, "tail", num_entities)):
            bad = (triples[:, col] < 0) | (triples[:, col] >= bound)
            if bool(bad.any()):
                i = int(bad.nonzero()[0, 0])
                raise ValueError(
                    f"{name}[{i}] has {what} id {int(triples[i, col])} out of range "
                    f"[0, {bound}) (num_entities={num_entities}); {int(bad.sum())} such row(s)"
                )
        if bool((triples[:, 1] < 0).any()):
            i = int((triples[:, 1] < 0).nonzero()[0, 0])
            raise ValueError(f"{name}[{i}] has negative relation id {int(triples[i, 1])}")
    return triples

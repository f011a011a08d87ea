"""A compact filtered MRR for early stopping inside agents.

The reported numbers come from ``kg.evaluation.ranking``, which agents never import. Same
protocol as the benchmark: both sides, filtered, realistic 1-based ranks (the mean of the
optimistic and the pessimistic rank), vectorised per batch with a dense filter mask.

Example:
    >>> import torch
    >>> class Perfect:
    ...     def score_tails(self, h, r):
    ...         return torch.nn.functional.one_hot(h, 3).float()
    ...     def score_heads(self, r, t):
    ...         return torch.nn.functional.one_hot(t, 3).float()
    >>> triples = torch.tensor([[0, 0, 0], [1, 0, 1]])
    >>> filtered_mrr(Perfect(), triples, triples, num_entities=3)
    1.0
"""

from __future__ import annotations

import torch
from torch import Tensor

__all__ = ["filtered_mrr", "split_validation"]


def _realistic_ranks(
    scores: Tensor, targets: Tensor, queries: Tensor, known: Tensor, num_entities: int
) -> Tensor:
    """Filtered realistic ranks ``[b]`` of ``targets`` among ``scores [b, N]``.

    ``known`` is the sorted unique ``query * N + answer`` of every true answer; ``queries``
    the ``[b]`` query keys of the batch.
    """
    candidates = queries[:, None] * num_entities + torch.arange(num_entities)
    mask = torch.isin(candidates, known)
    mask[torch.arange(targets.numel()), targets] = False
    scores = scores.float().masked_fill(mask, float("-inf"))
    true = scores.gather(1, targets[:, None])
    optimistic = (scores > true).sum(1) + 1
    pessimistic = (scores >= true).sum(1)
    return 0.5 * (optimistic + pessimistic).double()


@torch.no_grad()
def filtered_mrr(
    model: object,
    triples: Tensor,
    filter_triples: Tensor,
    num_entities: int,
    batch_size: int = 512,
) -> float:
    """Filtered, realistic, both-sides MRR of ``triples``.

    Args:
        model: A scorer with ``score_tails(h, r)`` and ``score_heads(r, t)`` (``[b, N]``).
        triples: ``[n, 3]`` evaluation triples.
        filter_triples: ``[m, 3]`` known true triples to filter (the evaluation triples are
            added).
        num_entities: Number of entities ``N``.
        batch_size: Queries per batch.

    Returns:
        The MRR in ``(0, 1]``; NaN when ``triples`` is empty.
    """
    triples = triples.long().cpu()
    if triples.numel() == 0:
        return float("nan")
    known_all = torch.cat([filter_triples.long().cpu(), triples])
    num_rel = int(known_all[:, 1].max()) + 1
    reciprocal = []
    for side in ("tail", "head"):
        anchor_col, answer_col = (0, 2) if side == "tail" else (2, 0)
        keys = known_all[:, anchor_col] * num_rel + known_all[:, 1]
        known = torch.unique(keys * num_entities + known_all[:, answer_col])
        for start in range(0, triples.shape[0], batch_size):
            h, r, t = triples[start : start + batch_size].unbind(1)
            anchor, target = (h, t) if side == "tail" else (t, h)
            scores = model.score_tails(h, r) if side == "tail" else model.score_heads(r, t)
            queries = anchor * num_rel + r
            ranks = _realistic_ranks(scores.cpu(), target, queries, known, num_entities)
            reciprocal.append(ranks.reciprocal())
    return float(torch.cat(reciprocal).mean())


def split_validation(
    triples: Tensor, fraction: float, seed: int = 0, min_train: int = 1
) -> tuple[Tensor, Tensor]:
    """Hold out a random ``fraction`` of the unique triples for early stopping.

    Triples whose head or tail would no longer appear in the training part are kept in it,
    so the held-out triples only use entities the model learns.

    Args:
        triples: ``[n, 3]`` triples.
        fraction: Share of unique triples to hold out, in ``[0, 1)``.
        seed: Seed of the choice.
        min_train: Fewest training triples to keep.

    Returns:
        ``(train, valid)`` long tensors.
    """
    if not 0.0 <= fraction < 1.0:
        raise ValueError(f"the validation fraction must lie in [0, 1), got {fraction}")
    triples = torch.unique(triples.long(), dim=0)
    order = torch.randperm(triples.shape[0], generator=torch.Generator().manual_seed(seed))
    wanted = min(round(fraction * triples.shape[0]), triples.shape[0] - min_train)
    if wanted <= 0:
        return triples, triples.new_zeros(0, 3)
    counts = torch.bincount(triples[:, [0, 2]].flatten())
    counts = counts.tolist()
    held, rows = torch.zeros(triples.shape[0], dtype=torch.bool), triples.tolist()
    taken = 0
    for index in order.tolist():
        h, _, t = rows[index]
        if counts[h] > 1 and counts[t] > 1 and (h != t or counts[h] > 2):
            held[index] = True
            counts[h] -= 1
            counts[t] -= 1
            taken += 1
            if taken >= wanted:
                break
    return triples[~held], triples[held]

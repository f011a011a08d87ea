"""The scorer protocol the evaluator ranks with, and adapters that give a model it.

* :class:`LinkScorer`: the protocol, ``score_tails`` and ``score_heads`` over all entities
  (the embedding models of :mod:`agents.kge` implement it directly).
* :class:`ElementwiseScorer` wraps a model that only scores triples elementwise (PyG
  ``KGEModel``).
* :class:`PrecomputedScorer` serves stored score matrices (used in tests and fixtures).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, runtime_checkable

import torch
from torch import Tensor

from kg.evaluation.triples import check_triples

__all__ = ["ElementwiseScorer", "LinkScorer", "PrecomputedScorer"]


@runtime_checkable
class LinkScorer(Protocol):
    """Anything that scores all candidate tails and all candidate heads of a batch.

    Higher scores are better. :func:`kg.evaluation.ranking.evaluate` calls both methods with
    ``[b]`` long id tensors, under ``torch.inference_mode``.
    """

    def score_tails(self, heads: Tensor, relations: Tensor) -> Tensor:
        """Scores ``[b, num_entities]`` of ``(heads[i], relations[i], e)`` for every ``e``."""
        ...

    def score_heads(self, relations: Tensor, tails: Tensor) -> Tensor:
        """Scores ``[b, num_entities]`` of ``(e, relations[i], tails[i])`` for every ``e``."""
        ...


class ElementwiseScorer:
    """A :class:`LinkScorer` for models that only score triples elementwise (PyG ``KGEModel``).

    Args:
        score_hrt: ``score_hrt(h[k], r[k], t[k]) -> scores[k]`` (higher = better).
        num_entities: Number of candidate entities.
        max_pairs: Most triples scored in one call (memory bound).
    """

    def __init__(
        self,
        score_hrt: Callable[[Tensor, Tensor, Tensor], Tensor],
        num_entities: int,
        max_pairs: int = 1 << 20,
    ) -> None:
        self.score_hrt = score_hrt
        self.num_entities = num_entities
        self.max_pairs = max_pairs

    def _score(self, anchors: Tensor, relations: Tensor, tail_side: bool) -> Tensor:
        n = self.num_entities
        step = max(1, self.max_pairs // n)
        cand = torch.arange(n, device=anchors.device)
        out = []
        for s in range(0, anchors.numel(), step):
            a, r = anchors[s : s + step], relations[s : s + step]
            b = a.numel()
            fixed, rel, other = a.repeat_interleave(n), r.repeat_interleave(n), cand.repeat(b)
            hs, ts = (fixed, other) if tail_side else (other, fixed)
            out.append(self.score_hrt(hs, rel, ts).reshape(b, n))
        return torch.cat(out)

    def score_tails(self, heads: Tensor, relations: Tensor) -> Tensor:
        """Scores ``[b, num_entities]`` over all tails."""
        return self._score(heads, relations, tail_side=True)

    def score_heads(self, relations: Tensor, tails: Tensor) -> Tensor:
        """Scores ``[b, num_entities]`` over all heads."""
        return self._score(tails, relations, tail_side=False)


class PrecomputedScorer:
    """Adapter for precomputed score matrices aligned with the rows of ``triples``.

    Row ``i`` of ``tail_scores`` scores every tail of query ``(h_i, r_i, ?)``; row ``i`` of
    ``head_scores`` every head of ``(?, r_i, t_i)``. Queries are looked up by key, so rows
    of triples that share a query must carry identical scores.

    Args:
        triples: ``[n, 3]`` long tensor the scores belong to.
        tail_scores: ``[n, num_entities]`` float tensor.
        head_scores: ``[n, num_entities]`` float tensor.

    Raises:
        ValueError: On mismatched shapes or inconsistent rows for one query.
    """

    def __init__(self, triples: Tensor, tail_scores: Tensor, head_scores: Tensor) -> None:
        for name, s in (("tail_scores", tail_scores), ("head_scores", head_scores)):
            if not isinstance(s, Tensor) or s.dim() != 2 or s.shape != tail_scores.shape:
                raise ValueError(
                    f"{name} must be a tensor of shape [len(triples), num_entities], the same "
                    f"for both sides; got {tuple(getattr(s, 'shape', ()))}"
                )
        triples = check_triples(triples, "triples", tail_scores.shape[1], allow_empty=False)
        n = triples.shape[0]
        if tail_scores.shape[0] != n:
            raise ValueError(
                f"tail_scores must have shape [len(triples), num_entities], "
                f"got {tuple(tail_scores.shape)} for {n} triples"
            )
        self._r = int(triples[:, 1].max()) + 1
        self._tables: dict[str, tuple[Tensor, Tensor]] = {}
        for side, anchor, s in (
            ("tail", triples[:, 0], tail_scores),
            ("head", triples[:, 2], head_scores),
        ):
            keys = anchor * self._r + triples[:, 1]
            uniq, inverse = torch.unique(keys, return_inverse=True)
            first = torch.full((uniq.numel(),), n, dtype=torch.long).scatter_reduce(
                0, inverse, torch.arange(n), reduce="amin"
            )
            same = torch.allclose(s, s[first[inverse]], rtol=0.0, atol=0.0, equal_nan=True)
            if not same:
                raise ValueError(f"{side}_scores differ between rows of the same {side} query")
            self._tables[side] = (uniq, s[first])

    def _lookup(self, side: str, anchors: Tensor, relations: Tensor) -> Tensor:
        uniq, table = self._tables[side]
        keys = anchors * self._r + relations
        pos = torch.searchsorted(uniq, keys).clamp_max(uniq.numel() - 1)
        if not bool((uniq[pos] == keys).all()) or bool((relations >= self._r).any()):
            raise ValueError(f"a {side} query has no precomputed scores")
        return table.index_select(0, pos)

    def score_tails(self, heads: Tensor, relations: Tensor) -> Tensor:
        """Precomputed scores ``[b, num_entities]`` over all tails."""
        return self._lookup("tail", heads, relations)

    def score_heads(self, relations: Tensor, tails: Tensor) -> Tensor:
        """Precomputed scores ``[b, num_entities]`` over all heads."""
        return self._lookup("head", tails, relations)

"""Vectorised rank-based evaluation of link prediction (the project's reported numbers).

Protocol (DESIGN.md, "Honest metrics"): every test triple ``(h, r, t)`` gives two queries,
``(h, r, ?)`` (tail side) and ``(?, r, t)`` (head side). The true entity is ranked against all
``num_entities`` candidates; higher score is better. Ranks are 1-based and ties are never
left to sort order:

* optimistic rank = 1 + #(candidates scoring strictly higher),
* pessimistic rank = #(candidates scoring higher or equal, the true one included),
* realistic rank = mean of the two (PyKEEN's ``realistic``), the headline number.

In the *filtered* setting every other known true answer of the query (from
``filter_triples``, e.g. train + valid + test for the final test) is removed from the
competition; the *raw* setting keeps them. Both are always computed when a filter is given.

Filtering is vectorised: the filter is stored once as CSR (sorted query keys, offsets, flat
answer ids); per batch the raw counts are taken over the dense score matrix and the
contributions of the filtered candidates are gathered and subtracted with ``index_add``.
There is no Python loop per query.

:func:`evaluate` ranks one set of triples once. :class:`RankingEvaluator` checks the triples and
builds the filter once and ranks any number of scorers with it: early stopping during training
(:func:`agents.kge.train_kge`) calls its :meth:`~RankingEvaluator.mrr` every few epochs, so
the number it stops on is the reported protocol itself.

Example:
    >>> import torch
    >>> from kg.evaluation.scorers import PrecomputedScorer
    >>> scores = torch.tensor([[0.1, 0.9, 0.5]])
    >>> triples = torch.tensor([[0, 0, 2]])
    >>> scorer = PrecomputedScorer(triples, tail_scores=scores, head_scores=scores)
    >>> res = evaluate(scorer, triples, num_entities=3)
    >>> res.metrics(side="tail", setting="raw")["mr"]
    2.0
    >>> round(RankingEvaluator(triples, num_entities=3).mrr(scorer), 4)  # (1/2 + 1/3) / 2
    0.4167
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch
from torch import Tensor

from kg.evaluation.metrics import RankingResult
from kg.evaluation.scorers import LinkScorer
from kg.evaluation.triples import check_triples

__all__ = ["FilterIndex", "LinkScorer", "RankingEvaluator", "RankingResult", "evaluate"]

#: ``score_tails(h_ids[b], r_ids[b]) -> scores[b, num_entities]`` over all tails.
TailScoreFn = Callable[[Tensor, Tensor], Tensor]
#: ``score_heads(r_ids[b], t_ids[b]) -> scores[b, num_entities]`` over all heads.
HeadScoreFn = Callable[[Tensor, Tensor], Tensor]


class FilterIndex:
    """CSR index of the known true answers of every query, for one side.

    For the tail side the query key of ``(h, r, t)`` is ``h * num_relations + r`` and the
    answer is ``t``; for the head side the key is ``t * num_relations + r`` and the answer
    is ``h``. Duplicate triples are removed.

    Args:
        triples: ``[m, 3]`` long tensor of known true triples (already validated).
        num_relations: Number of relations (all relation ids are smaller).
        side: ``"tail"`` or ``"head"``.
    """

    def __init__(self, triples: Tensor, num_relations: int, side: str) -> None:
        if side not in ("head", "tail"):
            raise ValueError(f"side must be 'head' or 'tail', got {side!r}")
        self.side = side
        self.num_relations = num_relations
        anchor, answer = (
            (triples[:, 0], triples[:, 2]) if side == "tail" else (triples[:, 2], triples[:, 0])
        )
        keys = anchor * num_relations + triples[:, 1]
        num_entities = int(answer.max()) + 1 if answer.numel() else 1
        flat = torch.unique(keys * num_entities + answer)  # sorted, deduplicated
        flat_keys = flat // num_entities
        #: Flat answer ids, grouped by query key.
        self.answers = flat % num_entities
        #: Sorted unique query keys.
        self.keys, counts = torch.unique_consecutive(flat_keys, return_counts=True)
        #: ``answers[offsets[i]:offsets[i + 1]]`` are the answers of ``keys[i]``.
        self.offsets = torch.zeros(self.keys.numel() + 1, dtype=torch.long)
        self.offsets[1:] = torch.cumsum(counts, 0)

    def query_keys(self, anchors: Tensor, relations: Tensor) -> Tensor:
        """Query keys of a batch (anchor = head for the tail side, tail for the head side)."""
        return anchors * self.num_relations + relations

    def lookup(self, keys: Tensor, targets: Tensor) -> tuple[Tensor, Tensor]:
        """Known true answers of a batch of queries, except each query's own target.

        Args:
            keys: ``[b]`` long query keys.
            targets: ``[b]`` long ids of each query's own answer (kept in competition).

        Returns:
            ``(rows, cols)``: flat ``[k]`` long tensors; ``cols[j]`` is a true answer of
            query ``rows[j]`` other than its target.
        """
        if self.keys.numel() == 0:
            empty = torch.zeros(0, dtype=torch.long)
            return empty, empty
        pos = torch.searchsorted(self.keys, keys).clamp_max(self.keys.numel() - 1)
        found = self.keys[pos] == keys
        starts = self.offsets[pos]
        counts = torch.where(found, self.offsets[pos + 1] - starts, 0)
        total = int(counts.sum())
        rows = torch.repeat_interleave(torch.arange(keys.numel()), counts, output_size=total)
        first = torch.cumsum(counts, 0) - counts
        flat = torch.arange(total) - first[rows] + starts[rows]
        cols = self.answers[flat]
        keep = cols != targets[rows]
        return rows[keep], cols[keep]


def _check_scores(scores: Tensor, batch: int, num_entities: int, side: str) -> None:
    if not isinstance(scores, Tensor):
        raise ValueError(f"the {side} scorer must return a torch.Tensor, got {type(scores)}")
    if tuple(scores.shape) != (batch, num_entities):
        raise ValueError(
            f"the {side} scorer returned shape {tuple(scores.shape)}, expected "
            f"[batch, num_entities] = [{batch}, {num_entities}]"
        )
    if not scores.dtype.is_floating_point:
        raise ValueError(f"the {side} scorer must return floating scores, got {scores.dtype}")
    # A NaN anywhere makes its row sum NaN: check the cheap sums, then the exact mask.
    if bool(torch.isnan(scores.sum(1)).any()) and bool(torch.isnan(scores).any()):
        raise ValueError(f"the {side} scorer returned NaN scores; ranks would be meaningless")


def _rank_batch(
    scores: Tensor, targets: Tensor, rows: Tensor | None, cols: Tensor | None
) -> tuple[Tensor, ...]:
    """Optimistic and pessimistic ranks: raw, then filtered when ``rows`` is given.

    Raw counts are taken over the dense ``[b, num_entities]`` scores; filtered counts
    subtract the contributions of the filtered candidates ``scores[rows, cols]``.
    """
    true = scores.gather(1, targets[:, None])
    # Comparing straight into a float buffer and summing it is ~3x faster than summing a
    # bool mask (which torch first copies to int64); 0/1 float sums are exact below 2**24.
    exact = torch.float32 if scores.shape[1] < 2**24 else torch.float64
    buf = torch.empty(scores.shape, dtype=exact, device=scores.device)
    raw_opt = torch.gt(scores, true, out=buf).sum(1).long() + 1
    raw_pes = torch.ge(scores, true, out=buf).sum(1).long()  # counts the true one itself
    if rows is None or cols is None:
        return raw_opt, raw_pes
    other, true_r = scores[rows, cols], true[rows, 0]
    filt_opt = raw_opt.index_add(0, rows, (other > true_r).long(), alpha=-1)
    filt_pes = raw_pes.index_add(0, rows, (other >= true_r).long(), alpha=-1)
    return raw_opt, raw_pes, filt_opt, filt_pes


@dataclass(frozen=True)
class _Batch:
    """One batch of queries of one side, with its filter looked up once."""

    heads: Tensor
    relations: Tensor
    tails: Tensor
    targets: Tensor
    rows: Tensor | None
    cols: Tensor | None


def _batches(
    triples: Tensor, side: str, index: FilterIndex | None, batch_size: int
) -> list[_Batch]:
    """The batches of one side; ``rows, cols``: the known answers to filter, per batch."""
    out = []
    for start in range(0, triples.shape[0], batch_size):
        h, r, t = triples[start : start + batch_size].unbind(1)
        anchor, target = (h, t) if side == "tail" else (t, h)
        rows = cols = None
        if index is not None:
            rows, cols = index.lookup(index.query_keys(anchor, r), target)
        out.append(_Batch(h, r, t, target, rows, cols))
    return out


def _rank_side(
    fn: TailScoreFn | HeadScoreFn,
    batches: list[_Batch],
    side: str,
    num_entities: int,
    device: torch.device | str | None,
) -> list[Tensor]:
    """Float64 ``[raw_opt, raw_pes(, filt_opt, filt_pes)]`` ranks of one side, batch by batch."""
    parts: list[tuple[Tensor, ...]] = []
    for batch in batches:
        h, r, t = batch.heads, batch.relations, batch.tails
        if device is not None:
            h, r, t = h.to(device), r.to(device), t.to(device)
        scores = fn(h, r) if side == "tail" else fn(r, t)
        _check_scores(scores, h.numel(), num_entities, side)
        dev = scores.device
        rows, cols = batch.rows, batch.cols
        if rows is not None and cols is not None and rows.device != dev:
            rows, cols = rows.to(dev), cols.to(dev)
        ranked = _rank_batch(scores, batch.targets.to(dev), rows, cols)
        parts.append(tuple(x.cpu() for x in ranked))
    return [torch.cat(p).to(torch.float64) for p in zip(*parts, strict=True)]


def _positive_int(value: object, name: str) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{name} must be a positive int, got {value!r}")


def _score_functions(
    scorer: LinkScorer | TailScoreFn, score_heads: HeadScoreFn | None
) -> tuple[TailScoreFn, HeadScoreFn]:
    if isinstance(scorer, LinkScorer):
        return scorer.score_tails, scorer.score_heads
    if callable(scorer):
        if score_heads is None:
            raise ValueError(
                "scorer is a plain tail-scoring function: pass score_heads=(r_ids, t_ids) -> "
                "[b, num_entities] too (both sides are always evaluated)"
            )
        return scorer, score_heads
    raise ValueError(f"scorer must be a LinkScorer or a callable, got {type(scorer)}")


class RankingEvaluator:
    """The ranking of one set of triples, prepared once, run on any number of scorers.

    The triples are checked, batched, and the known answers of every batch looked up in the
    filter at construction; :meth:`evaluate` then only scores and counts. Arguments as
    :func:`evaluate`.

    Raises:
        ValueError: On bad ids, shapes or sizes.
    """

    def __init__(
        self,
        triples: Tensor,
        num_entities: int,
        filter_triples: Tensor | None = None,
        batch_size: int = 512,
        *,
        num_relations: int | None = None,
        device: torch.device | str | None = None,
    ) -> None:
        _positive_int(num_entities, "num_entities")
        _positive_int(batch_size, "batch_size")
        if num_relations is not None:
            _positive_int(num_relations, "num_relations")
        self.triples = check_triples(triples, "triples", num_entities, False, num_relations)
        known = None
        if filter_triples is not None:
            known = check_triples(filter_triples, "filter_triples", num_entities, True,
                                  num_relations)  # fmt: skip
            known = torch.cat([known, self.triples])
        if num_relations is None:
            num_relations = int((self.triples if known is None else known)[:, 1].max()) + 1
        self.num_entities, self.num_relations = num_entities, num_relations
        self.batch_size, self.device = batch_size, device
        self.filtered = known is not None
        self._batches = {
            side: _batches(self.triples, side, None if known is None else
                           FilterIndex(known, num_relations, side), batch_size)
            for side in ("head", "tail")
        }  # fmt: skip

    def evaluate(
        self, scorer: LinkScorer | TailScoreFn, *, score_heads: HeadScoreFn | None = None
    ) -> RankingResult:
        """Rank every head and tail of the triples with ``scorer`` (see :func:`evaluate`).

        Raises:
            ValueError: On a bad scorer, or scores of the wrong shape, dtype or NaN.
        """
        functions = dict(zip(("tail", "head"), _score_functions(scorer, score_heads), strict=True))
        settings = ("raw", "filtered") if self.filtered else ("raw",)
        ranks: dict[tuple[str, str, str], Tensor] = {}
        with torch.inference_mode():
            for side in ("head", "tail"):
                counts = _rank_side(functions[side], self._batches[side], side,
                                    self.num_entities, self.device)  # fmt: skip
                for i, setting in enumerate(settings):
                    opt, pes = counts[2 * i], counts[2 * i + 1]
                    ranks[(setting, side, "optimistic")] = opt
                    ranks[(setting, side, "pessimistic")] = pes
                    ranks[(setting, side, "realistic")] = 0.5 * (opt + pes)
        return RankingResult(
            ranks=ranks,
            relations=self.triples[:, 1].clone(),
            num_entities=self.num_entities,
            num_relations=self.num_relations,
        )

    def mrr(self, scorer: LinkScorer) -> float:
        """The headline MRR of ``scorer``, the number early stopping maximises.

        Both sides, realistic ranks, filtered (raw when no filter was given).
        """
        setting = "filtered" if self.filtered else "raw"
        ranks = self.evaluate(scorer).get_ranks("both", "realistic", setting)
        return float(ranks.reciprocal().mean())


def evaluate(
    scorer: LinkScorer | TailScoreFn,
    triples: Tensor,
    num_entities: int,
    filter_triples: Tensor | None = None,
    batch_size: int = 512,
    *,
    score_heads: HeadScoreFn | None = None,
    num_relations: int | None = None,
    device: torch.device | str | None = None,
) -> RankingResult:
    """Rank every head and tail of ``triples`` against all entities.

    Args:
        scorer: A :class:`LinkScorer` (with ``score_tails`` and ``score_heads``), or a tail
            scoring function ``score_fn(h_ids, r_ids) -> [b, num_entities]`` together with
            ``score_heads``. Higher score = better. Called under ``torch.inference_mode``
            with ``[b]`` long id tensors.
        triples: ``[n, 3]`` long tensor of evaluation triples ``(h, r, t)``.
        num_entities: Number of candidate entities (width of every score row).
        filter_triples: ``[m, 3]`` known true triples to filter (train + valid + test for the
            final test; train + valid for validation). The evaluation triples are always
            added. None: no filtering, only raw ranks.
        batch_size: Queries scored at once (memory ~ ``batch_size * num_entities`` floats).
        score_heads: Head scoring function ``(r_ids, t_ids) -> [b, num_entities]``; required
            when ``scorer`` is a plain function.
        num_relations: Number of relations; default ``1 + max relation id`` seen.
        device: Device the id tensors are moved to before scoring (default: CPU). Ranks
            are counted on the device of the returned scores and returned on the CPU.

    Returns:
        A :class:`RankingResult` with raw (and filtered) ranks of both sides.

    Raises:
        ValueError: On bad ids, shapes, sizes, or scores of the wrong shape, dtype or NaN.
    """
    _score_functions(scorer, score_heads)  # a bad scorer is named before the triples
    evaluator = RankingEvaluator(triples, num_entities, filter_triples, batch_size,
                                 num_relations=num_relations, device=device)  # fmt: skip
    return evaluator.evaluate(scorer, score_heads=score_heads)

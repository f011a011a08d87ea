"""Alignment metrics as the entity-alignment literature reports them (OpenEA, DBP15K).

* **Ranking** (queries with a counterpart): the rank of the true counterpart among all
  candidates by similarity, 1-based and *realistic* (mean of the optimistic and pessimistic
  rank, so ties cost what they should), then Hits@1, Hits@10 and MRR from
  :func:`kg.evaluation.metrics.compute_metrics` (the project's one implementation).
* **Decision** (every query, with and without a counterpart): the paper's rule aligns a query
  to its most similar candidate when the similarity passes a threshold (for LINE-BFS: the
  distance is below one). A query aligned to its counterpart is a true positive; aligned to
  anything else, or aligned though it has no counterpart, a false positive. Precision
  ``TP / aligned``, recall ``TP / queries with a counterpart``, F1, at each threshold.
  :func:`select_threshold` picks the threshold of the best F1 on *validation* queries; the
  reported F1 is then read on other queries at that threshold.
"""

from __future__ import annotations

from dataclasses import dataclass

from torch import Tensor

from kg.evaluation.metrics import compute_metrics

#: Thresholds on the similarity scanned by :func:`threshold_curve` (0.00, 0.01, ..., 1.00).
THRESHOLDS: tuple[float, ...] = tuple(round(0.01 * k, 2) for k in range(101))


def realistic_ranks(similarity: Tensor, targets: Tensor) -> Tensor:
    """1-based realistic ranks of each query's target (queries with ``target >= 0`` only).

    Args:
        similarity: ``[Q, C]`` (``-inf`` for excluded candidates).
        targets: ``[Q]`` long target columns, ``-1`` for none.

    Returns:
        ``[Q']`` float64 ranks of the ``Q'`` queries that have a target, in order.
    """
    has = targets >= 0
    sim = similarity[has]
    true = sim.gather(1, targets[has][:, None])
    better = (sim > true).sum(1).double()
    ties = (sim == true).sum(1).double() - 1.0
    return better + 1.0 + ties / 2.0


def rank_metrics(similarity: Tensor, targets: Tensor) -> dict[str, float]:
    """Hits@1, Hits@10, MRR (and the rest of :data:`kg.evaluation.metrics.METRICS`)."""
    out = compute_metrics(realistic_ranks(similarity, targets))
    return {k: out[k] for k in ("count", "hits_at_1", "hits_at_10", "mrr", "mr")}


@dataclass(frozen=True)
class Decision:
    """Precision, recall and F1 of the threshold rule at one threshold."""

    threshold: float
    aligned: int
    true_positives: int
    with_counterpart: int
    precision: float
    recall: float
    f1: float

    def as_dict(self) -> dict[str, float]:
        """A JSON-serialisable form."""
        return dict(self.__dict__)


def best_candidates(similarity: Tensor) -> tuple[Tensor, Tensor]:
    """Each query's best similarity and its candidate (ties: the first column)."""
    best, col = similarity.max(dim=1)
    return best, col


def decide(similarity: Tensor, targets: Tensor, threshold: float) -> Decision:
    """The threshold rule at one threshold (``similarity >= threshold`` aligns)."""
    best, col = best_candidates(similarity)
    aligned = best >= threshold
    correct = aligned & (col == targets) & (targets >= 0)
    n_aligned, tp = int(aligned.sum()), int(correct.sum())
    positives = int((targets >= 0).sum())
    precision = tp / n_aligned if n_aligned else 0.0
    recall = tp / positives if positives else 0.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    return Decision(threshold, n_aligned, tp, positives, precision, recall, f1)


def threshold_curve(
    similarity: Tensor, targets: Tensor, thresholds: tuple[float, ...] = THRESHOLDS
) -> list[Decision]:
    """:func:`decide` at every threshold."""
    return [decide(similarity, targets, t) for t in thresholds]


def select_threshold(curve: list[Decision]) -> Decision:
    """The point of the best F1 (ties: the highest threshold, the more cautious rule)."""
    return max(curve, key=lambda d: (d.f1, d.threshold))


def curve_table(curve: list[Decision]) -> dict[str, list[float]]:
    """The curve as columns (for JSON and plots)."""
    return {
        "threshold": [d.threshold for d in curve],
        "precision": [d.precision for d in curve],
        "recall": [d.recall for d in curve],
        "f1": [d.f1 for d in curve],
    }

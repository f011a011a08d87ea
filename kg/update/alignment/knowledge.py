"""The knowledge aligner: what the knowledge bases hold, weighed by a model fitted on dev pairs.

Each (query, candidate) pair gets the features of :data:`FEATURES`, every one in ``[0, 1]``:

* ``string``: the baseline's trigram cosine (:func:`~kg.update.alignment.scorers.string_scores`);
* the lexical-semantic features of :mod:`~kg.update.alignment.lexical` (WordNet synonyms and
  hypernyms, the head of a compound over its modifiers, morphology, packaging participles);
* the description features of :mod:`~kg.update.alignment.text` (TF-IDF cosine, the
  candidate named in the query's defining sentence);
* ``line-bfs``: the paper's embedding similarity (eq. 7), when the model uses it.

**Model** (:func:`fit_model`): a conditional logit, the logistic regression of ranking. For
query ``q`` the score of candidate ``c`` is ``z = w . x(q, c) + b``; the model chooses among the
candidates and *none* (score 0): ``P(c | q) = exp(z_c) / (1 + sum exp(z))``. It is fitted by
maximum likelihood with an L2 penalty on ``w`` (L-BFGS), on validation queries only: those with
a counterpart teach which candidate wins, those without teach ``b``, the level that makes *none*
win. The pair's similarity is ``sigmoid(z)`` in ``[0, 1]``; the paper's decision rule then
aligns a query to its most similar candidate when that passes a threshold.

**Selection** (:func:`select_model`), all on the validation queries: ``K``-fold
cross-validation over queries (seeded) picks the L2 strength of :data:`L2_GRID` with the lowest
out-of-fold loss; the threshold of the best F1 is read on the out-of-fold similarities (each
query scored by a model that never saw it); the model is then refitted on every validation
query.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import torch
from scipy.optimize import minimize

from kg.update.alignment.evaluate import (
    Decision,
    rank_metrics,
    select_threshold,
    threshold_curve,
)
from kg.update.alignment.lexical import LEXICAL_FEATURES, NameReader, lexical_features
from kg.update.alignment.scorers import Scores, string_scores
from kg.update.alignment.task import AlignmentError, AlignmentTask
from kg.update.alignment.text import TEXT_FEATURES, text_features

#: Every feature the model may use, in column order.
FEATURES: tuple[str, ...] = ("string", *LEXICAL_FEATURES, *TEXT_FEATURES, "line-bfs")
#: L2 strengths tried by cross-validation (penalty ``l2 / 2 * |w|^2`` on the summed loss).
L2_GRID: tuple[float, ...] = (0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0)
#: Folds of the cross-validation over validation queries.
FOLDS = 5
#: Candidates per query the model is fitted on: the target and the highest by the unweighted
#: sum of the features (the others, far behind on every feature, add almost nothing to the
#: likelihood; scoring always covers every candidate).
SHORTLIST = 100


def feature_matrices(
    task: AlignmentTask, reader: NameReader, line_bfs: Scores | None = None
) -> dict[str, np.ndarray]:
    """Every feature of every (query, candidate) pair of ``task``: name -> ``[Q, C]`` float64.

    Args:
        task: The task (its labels feed the name features, its descriptions the text ones).
        reader: Reads names with WordNet.
        line_bfs: LINE-BFS similarities of the task (``None``: no ``line-bfs`` feature).
    """
    queries = [task.label(q) for q in task.queries]
    candidates = [task.label(c) for c in task.candidates]
    out = {"string": _finite(string_scores(task).similarity)}
    out |= lexical_features(reader, queries, candidates)
    out |= text_features(
        task.queries,
        task.candidates,
        task.descriptions,
        reader.base,
        lambda name: reader.read(task.label(name)).core,
    )
    if line_bfs is not None:
        if tuple(line_bfs.similarity.shape) != (len(queries), len(candidates)):
            raise AlignmentError("the LINE-BFS scores belong to another task")
        out["line-bfs"] = _finite(line_bfs.similarity)
    return out


def _finite(similarity: torch.Tensor) -> np.ndarray:
    return torch.nan_to_num(similarity, neginf=0.0).numpy().astype(np.float64)


@dataclass(frozen=True)
class KnowledgeModel:
    """A fitted knowledge aligner.

    Attributes:
        features: The features it weighs, in order.
        weights: One weight per feature.
        bias: The score of a candidate whose features are all 0 (against *none*'s 0).
        threshold: The similarity the decision rule requires (selected on validation).
        l2: The L2 strength it was fitted with.
    """

    features: tuple[str, ...]
    weights: tuple[float, ...]
    bias: float
    threshold: float = 0.5
    l2: float = 0.0

    def __post_init__(self) -> None:
        unknown = [f for f in self.features if f not in FEATURES]
        if unknown or len(self.weights) != len(self.features):
            raise AlignmentError(
                f"knowledge model: features {list(self.features)} (unknown {unknown}) and "
                f"{len(self.weights)} weights do not fit; features are {FEATURES}"
            )

    @property
    def uses_line_bfs(self) -> bool:
        """Whether scoring needs LINE-BFS similarities."""
        return "line-bfs" in self.features

    def logits(self, features: Mapping[str, np.ndarray]) -> np.ndarray:
        """``w . x + b`` of every pair, ``[Q, C]``."""
        missing = [f for f in self.features if f not in features]
        if missing:
            raise AlignmentError(f"knowledge model needs the features {missing}")
        out = np.full(features[self.features[0]].shape, self.bias)
        for name, weight in zip(self.features, self.weights, strict=True):
            out += weight * features[name]
        return out

    def similarity(self, features: Mapping[str, np.ndarray]) -> np.ndarray:
        """``sigmoid(w . x + b)`` of every pair, ``[Q, C]`` in ``[0, 1]``."""
        return 1.0 / (1.0 + np.exp(-self.logits(features)))

    def as_dict(self) -> dict[str, Any]:
        """A JSON-serialisable form (:meth:`from_dict` reads it back)."""
        return asdict(self) | {"features": list(self.features), "weights": list(self.weights)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> KnowledgeModel:
        """The model :meth:`as_dict` wrote."""
        return cls(
            tuple(data["features"]),
            tuple(float(w) for w in data["weights"]),
            float(data["bias"]),
            float(data.get("threshold", 0.5)),
            float(data.get("l2", 0.0)),
        )


def knowledge_scores(
    task: AlignmentTask, model: KnowledgeModel, features: Mapping[str, np.ndarray]
) -> Scores:
    """The model's similarities on ``task`` as :class:`Scores` (own column ``-inf``)."""
    sim = torch.from_numpy(model.similarity(features))
    sim = sim.masked_fill(task.self_mask(), float("-inf"))
    stats = {"threshold": model.threshold, "l2": model.l2}
    return Scores("knowledge", sim, None, stats)


def _stack(features: Mapping[str, np.ndarray], names: Sequence[str]) -> np.ndarray:
    return np.stack([features[n] for n in names], axis=-1)


def _shortlist(
    x: np.ndarray, target: np.ndarray, mask: np.ndarray, k: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each query's target and its ``k - 1`` other candidates of the largest feature sum.

    Returns:
        ``[Q, k', F]`` features, ``[Q]`` target positions (-1: none), ``[Q, k']`` validity.
    """
    if x.shape[1] <= k:
        return x, target, ~mask
    total = np.where(mask, -np.inf, x.sum(axis=2))
    rows = np.arange(len(target))
    has = target >= 0
    total[rows[has], target[has]] = np.inf  # the target always stays
    keep = np.argpartition(-total, k - 1, axis=1)[:, :k]
    where = np.full(len(target), -1)
    hit = keep == np.where(has, target, -2)[:, None]
    where[hit.any(axis=1)] = hit.argmax(axis=1)[hit.any(axis=1)]
    return x[rows[:, None], keep], where, ~mask[rows[:, None], keep]


def _loss(params: np.ndarray, x: np.ndarray, target: np.ndarray, valid: np.ndarray, l2: float):
    """Conditional-logit loss with a *none* option (score 0) and its gradient."""
    w, b = params[:-1], params[-1]
    z = np.where(valid, x @ w + b, -np.inf)
    log_z, rows = _log_partition(z), np.flatnonzero(target >= 0)
    loss = log_z.sum() - z[rows, target[rows]].sum() + 0.5 * l2 * float(w @ w)
    grad_z = np.exp(z - log_z[:, None])  # P(c | q)
    grad_z[rows, target[rows]] -= 1.0
    grad_z[~valid] = 0.0
    grad_w = np.einsum("qc,qcf->f", grad_z, x) + l2 * w
    return loss, np.append(grad_w, grad_z.sum())


def fit_model(
    features: Mapping[str, np.ndarray],
    targets: Sequence[int] | np.ndarray,
    mask: np.ndarray,
    names: Sequence[str],
    l2: float,
) -> KnowledgeModel:
    """Fits the conditional logit on queries with known targets (threshold left at 0.5).

    Args:
        features: Name -> ``[Q, C]`` matrices.
        targets: ``[Q]`` target columns, -1 for none.
        mask: ``[Q, C]`` True where a candidate is excluded (the query itself).
        names: The features to weigh.
        l2: L2 strength.
    """
    target = np.asarray(targets, dtype=np.int64)
    if not (target >= 0).any():
        raise AlignmentError("fitting the knowledge aligner needs queries with a counterpart")
    x, target, valid = _shortlist(_stack(features, names), target, mask, SHORTLIST)
    start = np.zeros(len(names) + 1)
    result = minimize(_loss, start, args=(x, target, valid, l2), jac=True, method="BFGS")
    w = result.x
    return KnowledgeModel(tuple(names), tuple(float(v) for v in w[:-1]), float(w[-1]), l2=l2)


@dataclass
class Selection:
    """What :func:`select_model` chose, and on what evidence (validation queries only).

    Attributes:
        model: Refitted on every validation query, with the selected threshold.
        cv: Per L2 strength: mean out-of-fold loss per query, Hits@1 and the best F1.
        out_of_fold: ``[Q, C]`` out-of-fold similarities at the chosen L2 (own column -inf).
        decision: The threshold rule at the chosen threshold, on the out-of-fold scores.
    """

    model: KnowledgeModel
    cv: dict[str, dict[str, float]] = field(default_factory=dict)
    out_of_fold: torch.Tensor | None = None
    decision: Decision | None = None


def select_model(
    task: AlignmentTask,
    features: Mapping[str, np.ndarray],
    names: Sequence[str] | None = None,
    l2s: Sequence[float] = L2_GRID,
    folds: int = FOLDS,
    seed: int = 0,
) -> Selection:
    """Cross-validated selection of the L2 strength and the threshold on a validation task.

    Args:
        task: The validation task (its targets are the labels).
        features: Its :func:`feature_matrices`.
        names: Features to weigh (default: every one of :data:`FEATURES` present).
        l2s: L2 strengths tried.
        folds: Cross-validation folds (over queries).
        seed: Seed of the fold assignment.
    """
    names = tuple(names or [f for f in FEATURES if f in features])
    targets = task.target_index().numpy()
    mask = task.self_mask().numpy()
    folds = max(2, min(folds, len(task.queries)))
    fold = np.random.default_rng(seed).permutation(len(task.queries)) % folds
    x = _stack(features, names)
    best: tuple[float, float, np.ndarray] | None = None
    cv: dict[str, dict[str, float]] = {}
    for l2 in l2s:
        logits = np.zeros(mask.shape)
        for k in range(folds):
            train = fold != k
            if not (targets[train] >= 0).any():
                continue
            part = {n: features[n][train] for n in names}
            model = fit_model(part, targets[train], mask[train], names, l2)
            logits[~train] = x[~train] @ np.asarray(model.weights) + model.bias
        held = _held_out_loss(logits, targets, ~mask)
        sim = _masked_sigmoid(logits, mask)
        ranks = rank_metrics(sim, torch.from_numpy(targets))
        f1 = select_threshold(threshold_curve(sim, torch.from_numpy(targets))).f1
        cv[f"{l2:g}"] = {"loss": held, "hits_at_1": ranks["hits_at_1"], "best_f1": f1}
        if best is None or held < best[0]:
            best = (held, l2, logits)
    assert best is not None
    _, l2, logits = best
    sim = _masked_sigmoid(logits, mask)
    decision = select_threshold(threshold_curve(sim, torch.from_numpy(targets)))
    model = fit_model(features, targets, mask, names, l2)
    model = KnowledgeModel(model.features, model.weights, model.bias, decision.threshold, l2)
    return Selection(model, cv, sim, decision)


def _log_partition(z: np.ndarray) -> np.ndarray:
    """``log(1 + sum_c exp(z_c))`` per row (the 1 is *none*), computed stably."""
    top = np.maximum(z.max(axis=1), 0.0)
    return top + np.log(np.exp(z - top[:, None]).sum(axis=1) + np.exp(-top))


def _held_out_loss(logits: np.ndarray, targets: np.ndarray, valid: np.ndarray) -> float:
    """Mean loss per query of out-of-fold logits (no penalty)."""
    z = np.where(valid, logits, -np.inf)
    rows = np.flatnonzero(targets >= 0)
    return float((_log_partition(z).sum() - z[rows, targets[rows]].sum()) / len(targets))


def _masked_sigmoid(logits: np.ndarray, mask: np.ndarray) -> torch.Tensor:
    sim = torch.from_numpy(1.0 / (1.0 + np.exp(-logits)))
    return sim.masked_fill(torch.from_numpy(mask), float("-inf"))

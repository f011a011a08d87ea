"""Rank-based link-prediction metrics, declared with their direction and range.

Every metric is a function of 1-based ranks (possibly fractional: a realistic rank is the
mean of an optimistic and a pessimistic rank). Declarations follow PyKEEN's
``rank_based_metrics``: each metric says whether higher is better and the range of its
values, so that tables and model selection never have to guess.

Example:
    >>> import torch
    >>> compute_metrics(torch.tensor([1.0, 2.0, 4.0]))["mrr"]  # doctest: +ELLIPSIS
    0.5833...
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import torch
from torch import Tensor


@dataclass(frozen=True)
class MetricSpec:
    """Declaration of one rank-based metric.

    Attributes:
        key: Machine name, used as the key in dictionaries and JSON (e.g. ``"hits_at_10"``).
        name: Human name for tables (e.g. ``"Hits@10"``).
        higher_is_better: True when larger values are better (PyKEEN's ``increasing``).
        lower: Smallest possible value.
        upper: Largest possible value (``math.inf`` when it depends on the number of
            entities, as for the mean rank, whose upper bound is ``num_entities``).
        lower_inclusive: Whether ``lower`` itself can be reached.
        upper_inclusive: Whether ``upper`` itself can be reached.
        k: The cut-off of a Hits@k metric, else None.
        description: One-line definition.
    """

    key: str
    name: str
    higher_is_better: bool
    lower: float
    upper: float
    lower_inclusive: bool
    upper_inclusive: bool
    k: int | None
    description: str

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-serialisable dict (``inf`` written as the string ``"inf"``)."""
        out = asdict(self)
        if math.isinf(self.upper):
            out["upper"] = "inf"
        return out


MRR = MetricSpec(
    key="mrr",
    name="MRR",
    higher_is_better=True,
    lower=0.0,
    upper=1.0,
    lower_inclusive=False,
    upper_inclusive=True,
    k=None,
    description="Mean reciprocal rank: mean of 1 / rank (PyKEEN inverse_harmonic_mean_rank).",
)


def _hits(k: int) -> MetricSpec:
    return MetricSpec(
        key=f"hits_at_{k}",
        name=f"Hits@{k}",
        higher_is_better=True,
        lower=0.0,
        upper=1.0,
        lower_inclusive=True,
        upper_inclusive=True,
        k=k,
        description=f"Fraction of queries whose rank is <= {k}.",
    )


HITS_AT_1 = _hits(1)
HITS_AT_3 = _hits(3)
HITS_AT_10 = _hits(10)

MR = MetricSpec(
    key="mr",
    name="MR",
    higher_is_better=False,
    lower=1.0,
    upper=math.inf,
    lower_inclusive=True,
    upper_inclusive=True,
    k=None,
    description="Mean rank (PyKEEN arithmetic_mean_rank); at most num_entities.",
)

#: The metrics reported for every side, setting and relation, in table order.
METRICS: tuple[MetricSpec, ...] = (MRR, HITS_AT_1, HITS_AT_3, HITS_AT_10, MR)

#: Lookup of a declaration by its key.
METRICS_BY_KEY: dict[str, MetricSpec] = {m.key: m for m in METRICS}


def _metric_values(ranks: Tensor, spec: MetricSpec) -> Tensor:
    """Per-query contribution of ``spec`` (its mean over queries is the metric)."""
    if spec.key == "mrr":
        return ranks.reciprocal()
    if spec.key == "mr":
        return ranks
    if spec.k is not None:
        return (ranks <= spec.k).to(ranks.dtype)
    raise ValueError(f"no formula for metric {spec.key!r}")


def compute_metrics(ranks: Tensor) -> dict[str, float]:
    """Compute every metric of :data:`METRICS` from 1-based ranks.

    Args:
        ranks: 1-D tensor of 1-based ranks (float; fractional realistic ranks allowed).

    Returns:
        Dict from metric key to value, plus ``"count"`` (number of ranks). With no ranks
        every metric is NaN.
    """
    ranks = ranks.to(torch.float64)
    out: dict[str, float] = {"count": int(ranks.numel())}
    for spec in METRICS:
        out[spec.key] = float(_metric_values(ranks, spec).mean()) if ranks.numel() else float("nan")
    return out


def compute_grouped_metrics(ranks: Tensor, groups: Tensor, num_groups: int) -> dict[str, Tensor]:
    """Compute every metric per group (e.g. per relation), vectorised with ``bincount``.

    Args:
        ranks: 1-D tensor of 1-based ranks, shape ``[n]``.
        groups: 1-D long tensor of group ids in ``[0, num_groups)``, shape ``[n]``.
        num_groups: Number of groups.

    Returns:
        Dict from metric key to a float64 tensor of shape ``[num_groups]`` (NaN for empty
        groups), plus ``"count"`` (long tensor of group sizes).
    """
    ranks = ranks.to(torch.float64)
    counts = torch.bincount(groups, minlength=num_groups)
    denom = counts.to(torch.float64)
    out: dict[str, Tensor] = {"count": counts}
    for spec in METRICS:
        sums = torch.bincount(groups, weights=_metric_values(ranks, spec), minlength=num_groups)
        out[spec.key] = torch.where(counts > 0, sums / denom.clamp_min(1), float("nan"))
    return out


SIDES: tuple[str, ...] = ("head", "tail", "both")
RANK_TYPES: tuple[str, ...] = ("optimistic", "pessimistic", "realistic")
SETTINGS: tuple[str, ...] = ("filtered", "raw")


def _check_choice(value: str, name: str, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise ValueError(f"{name} must be one of {choices}, got {value!r}")


@dataclass(frozen=True)
class RankingResult:
    """Per-query ranks of an evaluation and the metrics derived from them.

    Attributes:
        ranks: Map ``(setting, side, rank_type) -> [n]`` float64 1-based ranks, with
            ``setting`` in ``("filtered", "raw")`` (filtered only when a filter was given),
            ``side`` in ``("head", "tail")`` and ``rank_type`` in :data:`RANK_TYPES`. Entry
            ``i`` belongs to evaluation triple ``i``.
        relations: ``[n]`` long relation id of every evaluation triple.
        num_entities: Number of candidate entities.
        num_relations: Number of relations.
    """

    ranks: dict[tuple[str, str, str], Tensor]
    relations: Tensor
    num_entities: int
    num_relations: int

    @property
    def settings(self) -> tuple[str, ...]:
        """Settings that were computed, ``("filtered", "raw")`` or ``("raw",)``."""
        return tuple(s for s in SETTINGS if (s, "tail", "realistic") in self.ranks)

    @property
    def num_triples(self) -> int:
        """Number of evaluation triples (each gives one head and one tail query)."""
        return int(self.relations.numel())

    def get_ranks(
        self, side: str = "both", rank_type: str = "realistic", setting: str = "filtered"
    ) -> Tensor:
        """Return the 1-based ranks of one side (``"both"``: head ranks, then tail ranks).

        Raises:
            ValueError: On an unknown choice, or ``"filtered"`` when no filter was given.
        """
        _check_choice(side, "side", SIDES)
        _check_choice(rank_type, "rank_type", RANK_TYPES)
        _check_choice(setting, "setting", SETTINGS)
        if setting not in self.settings:
            raise ValueError("no filtered ranks: evaluate() was called without filter_triples")
        if side == "both":
            return torch.cat([self.ranks[(setting, s, rank_type)] for s in ("head", "tail")])
        return self.ranks[(setting, side, rank_type)]

    def metrics(
        self, side: str = "both", rank_type: str = "realistic", setting: str = "filtered"
    ) -> dict[str, float]:
        """Return every metric of :data:`METRICS` (and ``"count"``) for one selection."""
        return compute_metrics(self.get_ranks(side, rank_type, setting))

    def per_relation(
        self, side: str = "both", rank_type: str = "realistic", setting: str = "filtered"
    ) -> dict[int, dict[str, float]]:
        """Return the metrics of each relation that occurs among the evaluation triples."""
        ranks = self.get_ranks(side, rank_type, setting)
        groups = self.relations.repeat(2) if side == "both" else self.relations
        grouped = compute_grouped_metrics(ranks, groups, self.num_relations)
        present = grouped["count"].nonzero().flatten().tolist()
        return {
            rel: {k: (int(v[rel]) if k == "count" else float(v[rel])) for k, v in grouped.items()}
            for rel in present
        }

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-serialisable summary.

        Layout: ``metrics[setting][side][rank_type][metric_key]``,
        ``per_relation[setting][str(relation_id)][side][metric_key]`` (realistic ranks),
        ``metric_specs`` (declarations) and the sizes.
        """
        return {
            "num_triples": self.num_triples,
            "num_queries": 2 * self.num_triples,
            "num_entities": self.num_entities,
            "num_relations": self.num_relations,
            "settings": list(self.settings),
            "rank_base": 1,
            "metrics": {
                setting: {
                    side: {rt: self.metrics(side, rt, setting) for rt in RANK_TYPES}
                    for side in SIDES
                }
                for setting in self.settings
            },
            "per_relation": {
                setting: _nest_per_relation(
                    {side: self.per_relation(side, "realistic", setting) for side in SIDES}
                )
                for setting in self.settings
            },
            "metric_specs": [spec.to_dict() for spec in METRICS],
        }

    def summary(self, rank_type: str = "realistic") -> str:
        """Return a plain-text table of the metrics for every setting and side."""
        head = f"{'setting':<9} {'side':<5} " + " ".join(f"{m.name:>8}" for m in METRICS)
        lines = [
            f"{self.num_triples} triples x 2 sides, {self.num_entities} entities, "
            f"{rank_type} 1-based ranks",
            head,
            "-" * len(head),
        ]
        for setting in self.settings:
            for side in SIDES:
                vals = self.metrics(side, rank_type, setting)
                cells = " ".join(
                    f"{vals[m.key]:>8.2f}" if m.key == "mr" else f"{vals[m.key]:>8.4f}"
                    for m in METRICS
                )
                lines.append(f"{setting:<9} {side:<5} {cells}")
        return "\n".join(lines)


def _nest_per_relation(
    by_side: dict[str, dict[int, dict[str, float]]],
) -> dict[str, dict[str, dict[str, float]]]:
    """Reorder ``side -> relation -> metrics`` as ``str(relation) -> side -> metrics``."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    for side, rels in by_side.items():
        for rel, vals in rels.items():
            out.setdefault(str(rel), {})[side] = vals
    return out

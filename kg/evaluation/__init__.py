"""Link-prediction evaluation: the one ranking evaluator, its metrics, scorers and checks.

Agents' early stopping and every benchmark rank triples with :mod:`~kg.evaluation.ranking`;
nothing else ranks triples (PyKEEN keeps evaluation apart from models in the same way).

* :mod:`~kg.evaluation.ranking`: :func:`evaluate`, :class:`RankingEvaluator` (prepared once,
  run every few epochs by early stopping), :class:`FilterIndex`.
* :mod:`~kg.evaluation.metrics`: the metrics with their direction and range,
  :class:`RankingResult`.
* :mod:`~kg.evaluation.scorers`: the scorer protocol :class:`LinkScorer` and adapters giving a
  model it (:class:`ElementwiseScorer`, :class:`PrecomputedScorer`).
* :mod:`~kg.evaluation.triples`: validation of ``[n, 3]`` id tensors.
"""

from kg.evaluation.metrics import METRICS, MetricSpec, RankingResult, compute_metrics
from kg.evaluation.ranking import FilterIndex, RankingEvaluator, evaluate
from kg.evaluation.scorers import ElementwiseScorer, LinkScorer, PrecomputedScorer
from kg.evaluation.triples import check_triples

__all__ = [
    "METRICS",
    "ElementwiseScorer",
    "FilterIndex",
    "LinkScorer",
    "MetricSpec",
    "PrecomputedScorer",
    "RankingEvaluator",
    "RankingResult",
    "check_triples",
    "compute_metrics",
    "evaluate",
]

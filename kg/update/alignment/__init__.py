"""Entity alignment (paper, section 5.1): LINE-BFS distance with a threshold, string similarity.

* :mod:`~kg.update.alignment.task`: :class:`AlignmentTask` (graph, queries, candidates).
* :mod:`~kg.update.alignment.scorers`: the methods ``string`` (the baseline), ``line-bfs``
  (eq. 7) and ``combined``.
* :mod:`~kg.update.alignment.knowledge`: the knowledge aligner, a conditional logit fitted on
  dev pairs over string, WordNet (:mod:`~kg.update.alignment.lexical`), description
  (:mod:`~kg.update.alignment.text`) and, optionally, LINE-BFS features.
* :mod:`~kg.update.alignment.evaluate`: Hits@1/10 and MRR of the counterpart's rank;
  precision / recall / F1 of the threshold rule across thresholds.
* :mod:`~kg.update.alignment.gold`: the hand-checked gold pairs of SkillKG names.
* :mod:`~kg.update.alignment.synthetic`: the synthetic two-view benchmark.
"""

from kg.update.alignment.evaluate import (
    Decision,
    decide,
    rank_metrics,
    select_threshold,
    threshold_curve,
)
from kg.update.alignment.scorers import (
    METHODS,
    Scores,
    combine,
    line_bfs_scores,
    string_scores,
)
from kg.update.alignment.task import AlignmentError, AlignmentTask

__all__ = [
    "METHODS",
    "AlignmentError",
    "AlignmentTask",
    "Decision",
    "Scores",
    "combine",
    "decide",
    "line_bfs_scores",
    "rank_metrics",
    "select_threshold",
    "string_scores",
    "threshold_curve",
]

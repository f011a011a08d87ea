"""Link-prediction evaluation: the one ranking evaluator, its metrics, scorers and checks.

Agents' early stopping and every benchmark rank triples with :func:`evaluate`; nothing else
ranks triples (PyKEEN keeps evaluation apart from models in the same way).

* :mod:`~kg.evaluation.ranking`: :func:`evaluate`, :class:`FilterIndex`, the scorer protocol.
* :mod:`~kg.evaluation.metrics`: the metrics with their direction and range,
  :class:`RankingResult`.
* :mod:`~kg.evaluation.scorers`: adapters giving a model the scorer protocol.
* :mod:`~kg.evaluation.triples`: validation of ``[n, 3]`` id tensors.
"""

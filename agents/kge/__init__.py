"""Knowledge-graph embedding models for link prediction and template selection.

Models (PyG ``nn.kge`` style: ``forward`` scores triples, ``score_tails`` / ``score_heads``
score all candidates): :class:`TransE`, :class:`DistMult`, :class:`RGCN`, and the LINE-BFS
graph embedding of the paper (:class:`LineBFS`), whose embeddings initialise TransE.
:func:`train_kge` trains any of them on id triples within an epoch budget; early stopping
maximises the caller's ``validate``, the validation MRR of the project's one evaluator
(:meth:`kg.evaluation.ranking.RankingEvaluator.mrr`) for the agents and the benchmark alike.

Example:
    >>> import torch
    >>> from agents.kge import TransEConfig, train_kge
    >>> triples = torch.tensor([[0, 0, 1], [1, 0, 2]])
    >>> model, history = train_kge("transe", triples, 3, 1, TransEConfig(epochs=1))
    >>> model.score_heads(torch.tensor([0]), torch.tensor([2])).shape
    torch.Size([1, 3])
"""

from agents.kge.configs import (
    CONFIGS,
    DistMultConfig,
    KGEConfig,
    LineBFSTransEConfig,
    RGCNConfig,
    TransEConfig,
    config_from_dict,
)
from agents.kge.models import DistMult, TransE, pairwise_distance
from agents.kge.rgcn import RGCN, BasisRGCNConv
from agents.kge.training import (
    MODELS,
    EpochRecord,
    History,
    build_model,
    load_checkpoint,
    save_checkpoint,
    split_validation,
    train_kge,
)
from kg.embedding.line_bfs import (
    CdfSampler,
    LineBFS,
    LineBFSConfig,
    bfs_contexts,
    fit_line_bfs,
    negative_sampler,
)

__all__ = [
    "CONFIGS",
    "MODELS",
    "RGCN",
    "BasisRGCNConv",
    "CdfSampler",
    "DistMult",
    "DistMultConfig",
    "EpochRecord",
    "History",
    "KGEConfig",
    "LineBFS",
    "LineBFSConfig",
    "LineBFSTransEConfig",
    "RGCNConfig",
    "TransE",
    "TransEConfig",
    "bfs_contexts",
    "build_model",
    "config_from_dict",
    "fit_line_bfs",
    "load_checkpoint",
    "negative_sampler",
    "pairwise_distance",
    "save_checkpoint",
    "split_validation",
    "train_kge",
]

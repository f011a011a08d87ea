"""Embedding agents: choose the prior template whose embedding is nearest to the new task's.

The agent trains a link-prediction model (:mod:`agents.kge`) on the knowledge base's triples
and scores each prior by the negative Euclidean distance between the new task's embedding and
the prior's (paper, section 6.2), plus, weighted by ``object_weight``, the distance between
the mean embeddings of their objects (:func:`kg.transfer.task_objects`: a task's ``object``
edges or, for a task named ``Action_Object``, the object named after it). A new task the
knowledge base does not hold is placed by its objects alone.

Early stopping uses a held-out slice of the knowledge base's triples
(:func:`agents.kge.validation.split_validation`) and the compact filtered MRR of
:mod:`agents.kge.validation`; the held-out triples are not trained on.

Example:
    >>> from kg.makedrink import build_make_drink_kb
    >>> kb = build_make_drink_kb()
    >>> agent = EmbeddingAgent("distmult").fit(kb)  # doctest: +SKIP
    >>> agent.choose(kb, "Pour_Coffee_e.t", ["Pour_Soda_a.t", "Pour_Coffee_a.t"])  # doctest: +SKIP
    'Pour_Coffee_a.t'
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch
from torch import Tensor

from agents.base import Agent
from agents.kge.configs import CONFIGS, KGEConfig
from agents.kge.training import History, load_checkpoint, save_checkpoint, train_kge
from agents.kge.validation import filtered_mrr, split_validation
from kg.errors import StoreError
from kg.schema import RELATIONS
from kg.store import KnowledgeBase
from kg.store.export import GraphIndex

__all__ = ["EmbeddingAgent"]


def _task_objects(kb: KnowledgeBase, task: str) -> list[str]:
    """The objects of a task (``kg.transfer.task_objects``; ``object`` edges as a fallback)."""
    try:
        from kg.transfer import task_objects
    except ImportError:  # pragma: no cover - kg.transfer is part of the project
        return kb.neighbours(task, "object") if kb.has_entity(task) else []
    try:
        return task_objects(kb, task)
    except StoreError:
        return []


class EmbeddingAgent(Agent):
    """Template selection by embedding distance.

    Args:
        model: ``"transe"``, ``"distmult"``, ``"rgcn"`` or ``"line-bfs"``.
        config: Training hyperparameters; default ``CONFIGS[model]()``.
        seed: Seed of the validation slice and of training.
        valid_fraction: Share of the triples held out for early stopping (0: none; then
            training runs for ``config.epochs`` or its time budget on every triple).
        object_weight: Weight of the object-embedding distance in the score (0: off).
    """

    def __init__(
        self,
        model: str = "line-bfs",
        config: KGEConfig | None = None,
        seed: int = 0,
        valid_fraction: float = 0.05,
        object_weight: float = 1.0,
    ) -> None:
        if model not in CONFIGS:
            raise ValueError(f"unknown embedding model {model!r}; known: {', '.join(CONFIGS)}")
        if not 0.0 <= valid_fraction < 1.0:
            raise ValueError(f"valid_fraction must lie in [0, 1), got {valid_fraction}")
        if object_weight < 0 or not math.isfinite(object_weight):
            raise ValueError(f"object_weight must be finite and >= 0, got {object_weight}")
        self.name = model
        self.config = config if config is not None else CONFIGS[model]()
        self.seed, self.valid_fraction, self.object_weight = seed, valid_fraction, object_weight
        self.model: torch.nn.Module | None = None
        self.history: History | None = None
        self.names: tuple[str, ...] = ()
        self._ids: dict[str, int] = {}
        self._vectors: Tensor | None = None

    # ------------------------------------------------------------------ fitting
    def fit(self, kb: KnowledgeBase) -> EmbeddingAgent:
        """Train the embedding model on the knowledge base's triples; returns ``self``.

        Raises:
            ValueError: If the knowledge base holds no triples.
        """
        index = GraphIndex.build(kb)
        if index.edge_type.size == 0:
            raise ValueError(f"{self.name}: the knowledge base holds no triples to learn from")
        triples = torch.from_numpy(
            np.stack([index.edge_index[0], index.edge_type, index.edge_index[1]], 1)
        )
        train, valid = split_validation(triples, self.valid_fraction, seed=self.seed)
        num_entities = len(index.names)

        def validate(model: torch.nn.Module) -> float:
            return filtered_mrr(model, valid, triples, num_entities)

        self.model, self.history = train_kge(
            self.name,
            train,
            num_entities,
            len(RELATIONS),
            self.config,
            validate=validate if valid.shape[0] else None,
            seed=self.seed,
        )
        self._set_index(index.names)
        return self

    def _set_index(self, names: Sequence[str]) -> None:
        self.names = tuple(names)
        self._ids = {name: i for i, name in enumerate(self.names)}
        with torch.no_grad():
            self._vectors = self.model.entity_vectors().detach().clone()

    # ------------------------------------------------------------------ scoring
    def embedding(self, name: str) -> Tensor:
        """The embedding ``[d]`` of an entity of the fitted knowledge base.

        Raises:
            ValueError: If the agent is not fitted or the entity is unknown to it.
        """
        vectors = self._require_fitted()
        if name not in self._ids:
            raise ValueError(
                f"{self.name}: {name!r} was not in the knowledge base it was fitted on"
            )
        return vectors[self._ids[name]]

    def _object_vector(self, kb: KnowledgeBase, task: str) -> Tensor | None:
        known = [o for o in _task_objects(kb, task) if o in self._ids]
        return torch.stack([self.embedding(o) for o in known]).mean(0) if known else None

    def scores(self, kb: KnowledgeBase, task: str, priors: Sequence[str]) -> list[float]:
        """Negative distance of each prior to ``task`` (task and object embeddings).

        Raises:
            ValueError: If the agent is not fitted, a prior is unknown to it, or the task
                has neither an embedding nor objects with one.
        """
        self._require_fitted()
        task_vec = self.embedding(task) if task in self._ids else None
        task_obj = self._object_vector(kb, task) if self.object_weight > 0 else None
        if task_vec is None and task_obj is None:
            raise ValueError(
                f"{self.name}: new task {task!r} has no embedding and no objects with one; add "
                "it (with its 'object' edges) to the knowledge base before fitting"
            )
        out = []
        for prior in priors:
            prior_vec = self.embedding(prior)
            distance = 0.0
            if task_vec is not None:
                distance += float((task_vec - prior_vec).norm())
            prior_obj = self._object_vector(kb, prior) if task_obj is not None else None
            if task_obj is not None and prior_obj is not None:
                distance += self.object_weight * float((task_obj - prior_obj).norm())
            out.append(-distance)
        return out

    def _require_fitted(self) -> Tensor:
        if self._vectors is None:
            raise ValueError(f"{self.name}: call fit(kb) before scoring")
        return self._vectors

    # -------------------------------------------------------------- checkpoints
    def save(self, path: str | Path) -> Path:
        """Save the fitted model, its config and the entity names to one ``.pt`` file."""
        self._require_fitted()
        return save_checkpoint(
            path, self.model, self.name, self.config, self.names, RELATIONS, self.history
        )

    @classmethod
    def load(cls, path: str | Path, object_weight: float = 1.0) -> EmbeddingAgent:
        """Load an agent saved by :meth:`save`.

        Raises:
            ValueError: If the file is not a checkpoint or holds no entity names.
        """
        model, info = load_checkpoint(path)
        if not info.get("entity_names"):
            raise ValueError(f"{path}: the checkpoint holds no entity names")
        agent = cls(str(info["name"]), info["config"], object_weight=object_weight)
        agent.model = model
        agent._set_index(info["entity_names"])
        return agent

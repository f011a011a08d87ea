"""Embedding agents: choose the prior template whose embedding is nearest to the new task's.

The agent trains a link-prediction model (:mod:`agents.kge`) on the knowledge base's triples
and scores each prior by a negative distance between the new task and the prior in the
embedding space (paper, section 6.2). The embeddings are compared on the unit sphere (cosine
geometry, so that the four models' different scales do not matter) and *relation-aware*
(:mod:`agents.kge.neighbourhood`):

* **task**: the task's relation-specific neighbourhoods other than its objects (its
  ``instanceof`` task type, for a test task) against the prior's, weighted by
  ``type_weight``; the two task nodes' own embeddings, weighted by ``node_weight`` (default
  0: a test task node has two edges, so its own vector is barely trained and mostly noise);
* **objects** (:func:`kg.transfer.task_objects`, paired role by role), weighted by
  ``object_weight``: for every relation path up to ``object_hops`` long that both objects
  have (the object itself, its category, form, packaging and material, what the packaging
  affords, ...), the Chamfer distance between the embeddings at its end, averaged over the
  paths. Each property of an object counts once, so what the object *is* (its form and
  packaging) weighs as much as what it is called after (its category).

Only the knowledge base's graph and the learned embeddings are used. A new task the
knowledge base does not hold is placed by its objects alone.

The weights are not tuned on any test task: unless they are given to the constructor,
:meth:`EmbeddingAgent.fit` selects them by leave-one-out on the knowledge base's own prior
templates (:mod:`agents.choice_selection`) and keeps the table in
:attr:`EmbeddingAgent.choice_selection`. Given weights are used as they are (no selection).

**LINE-BFS against the paper (section 5), checked for issue 12.** Faithful: contexts are
breadth-first neighbourhoods (:func:`kg.embedding.line_bfs.bfs_contexts`), trained with LINE's
objective (eqs. 2-5, ``lambda_i = d_i``, ``p_hat = w_ij / d_i``) under negative sampling (eq. 6,
``K = 5`` negatives from the ``degree^0.75`` distribution); the LINE vectors are TransE's
initial entity values and TransE is then trained with cross-entropy (section 5.2, eq. 8).
Departures, each deliberate:

* the BFS follows edges both ways by default (the paper speaks of directed edges and
  out-degree ``d_i``; ``LineBFSConfig(directed=True)`` gives that reading); contexts reach 2
  hops, hop ``h`` weighted ``d_i P^h[i, j] / h`` (the paper gives neither depth nor hop weight);
* first- and second-order proximities are both trained, each half L2-normalised and
  concatenated (LINE's own convention; the paper does not say which order); Adam instead of
  LINE's SGD with linear decay, and groups of ``share`` pairs share their negative draws;
* the pretraining budget (250,000 edge samples) and TransE's epoch budget are selected on
  validation MRR (:data:`agents.kge.configs.SELECTION`);
* the template is chosen by the relation-aware distance above on unit-length vectors, not
  by the plain Euclidean distance (eq. 7) between the two task nodes' own embeddings: a test
  task node has two edges, so its own vector is barely trained. ``EmbeddingAgent("line-bfs",
  node_weight=1, type_weight=0, object_weight=0)`` is the paper's rule (Euclidean distance on
  unit vectors orders priors as cosine does).

Early stopping uses a held-out slice of the knowledge base's triples
(:func:`agents.kge.split_validation`; they are not trained on) and the filtered validation
MRR of the project's one evaluator (:class:`kg.evaluation.ranking.RankingEvaluator`), the
protocol the link-prediction benchmark reports.

Example:
    >>> from kg.makedrink import build_make_drink_kb
    >>> kb = build_make_drink_kb()
    >>> agent = EmbeddingAgent("distmult").fit(kb)  # doctest: +SKIP
    >>> agent.choose(kb, "Pour_Coffee_e.t", ["Pour_Soda_a.t", "Pour_Coffee_a.t"])  # doctest: +SKIP
    'Pour_Soda_a.t'
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch
from torch import Tensor

from agents.base import Agent
from agents.choice_selection import (
    DEFAULT_WEIGHTS,
    ChoiceSelection,
    ChoiceWeights,
    held_out_edges,
    leave_one_out,
)
from agents.kge.configs import CONFIGS, KGEConfig
from agents.kge.neighbourhood import Paths, neighbourhood_distance, relation_paths
from agents.kge.training import (
    History,
    load_checkpoint,
    save_checkpoint,
    split_validation,
    train_kge,
)
from kg.errors import StoreError
from kg.evaluation.ranking import RankingEvaluator
from kg.schema import RELATIONS
from kg.store import KnowledgeBase
from kg.store.export import GraphIndex
from kg.transfer import task_objects

__all__ = ["EmbeddingAgent", "kb_triples"]


def kb_triples(kb: KnowledgeBase) -> tuple[Tensor, tuple[str, ...]]:
    """The knowledge base's triples as ``[n, 3]`` ids and the entity names (id order).

    Relation ids are positions in :data:`kg.schema.RELATIONS`.
    """
    index = GraphIndex.build(kb)
    triples = np.stack([index.edge_index[0], index.edge_type, index.edge_index[1]], 1)
    return torch.from_numpy(triples).long(), tuple(index.names)


def _task_objects(kb: KnowledgeBase, task: str) -> list[str]:
    """The objects of a task (:func:`kg.transfer.task_objects`; none for an unknown task)."""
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
            training runs ``config.epochs`` epochs on every triple).
        object_weight: Weight of the objects' neighbourhood distance in the score (0: off).
        type_weight: Weight of the tasks' non-object neighbourhood distance (task type).
        node_weight: Weight of the distance between the two task nodes' own embeddings.
        object_hops: Longest relation path of the objects' neighbourhoods (0: the object
            embeddings alone).

    The four weights default to ``None``: if all are, :meth:`fit` selects them by
    leave-one-out on the knowledge base's priors (:meth:`select_choice_weights`; until then
    :data:`agents.choice_selection.DEFAULT_WEIGHTS` apply). If any is given, the given ones
    (the others at their defaults) are used and nothing is selected.

    Attributes:
        weights_source: ``"selected"`` (leave-one-out on the priors), ``"given"`` or
            ``"default"`` (not fitted, or loaded without a knowledge base).
        choice_selection: The leave-one-out selection (weights and table), or ``None``.
    """

    def __init__(
        self,
        model: str = "line-bfs",
        config: KGEConfig | None = None,
        seed: int = 0,
        valid_fraction: float = 0.05,
        object_weight: float | None = None,
        type_weight: float | None = None,
        node_weight: float | None = None,
        object_hops: int | None = None,
    ) -> None:
        if model not in CONFIGS:
            raise ValueError(f"unknown embedding model {model!r}; known: {', '.join(CONFIGS)}")
        if not 0.0 <= valid_fraction < 1.0:
            raise ValueError(f"valid_fraction must lie in [0, 1), got {valid_fraction}")
        given = (object_weight, type_weight, node_weight, object_hops)
        self.select_weights = all(value is None for value in given)
        self.weights_source = "default" if self.select_weights else "given"
        self.choice_selection: ChoiceSelection | None = None
        d = DEFAULT_WEIGHTS
        object_weight = d.object_weight if object_weight is None else object_weight
        type_weight = d.type_weight if type_weight is None else type_weight
        node_weight = d.node_weight if node_weight is None else node_weight
        object_hops = d.object_hops if object_hops is None else object_hops
        for label, weight in (("object_weight", object_weight), ("type_weight", type_weight),
                              ("node_weight", node_weight)):  # fmt: skip
            if weight < 0 or not math.isfinite(weight):
                raise ValueError(f"{label} must be finite and >= 0, got {weight}")
        if object_hops < 0:
            raise ValueError(f"object_hops must be >= 0, got {object_hops}")
        self.name = model
        self.config = config if config is not None else CONFIGS[model]()
        self.seed, self.valid_fraction, self.object_weight = seed, valid_fraction, object_weight
        self.type_weight, self.node_weight, self.object_hops = type_weight, node_weight, object_hops
        self.model: torch.nn.Module | None = None
        self.history: History | None = None
        self.names: tuple[str, ...] = ()
        self._ids: dict[str, int] = {}
        self._vectors: Tensor | None = None
        self._unit: Tensor | None = None
        self._paths: dict[tuple[str, int], Paths] = {}

    # ------------------------------------------------------------------ fitting
    def fit(self, kb: KnowledgeBase) -> EmbeddingAgent:
        """Train the embedding model on the knowledge base's triples; returns ``self``.

        Unless weights were given to the constructor, the choice weights are then selected by
        leave-one-out on the knowledge base's priors (:meth:`select_choice_weights`).

        Raises:
            ValueError: If the knowledge base holds no triples.
        """
        triples, names = kb_triples(kb)
        if triples.shape[0] == 0:
            raise ValueError(f"{self.name}: the knowledge base holds no triples to learn from")
        train, valid = split_validation(triples, self.valid_fraction, seed=self.seed)
        num_entities, num_relations = len(names), len(RELATIONS)
        validate = None
        if valid.shape[0]:  # filtered with every triple of the knowledge base
            validate = RankingEvaluator(valid, num_entities, triples,
                                        num_relations=num_relations).mrr  # fmt: skip
        self.model, self.history = train_kge(
            self.name,
            train,
            num_entities,
            num_relations,
            self.config,
            validate=validate,
            seed=self.seed,
        )
        self._set_index(names)
        if self.select_weights:
            self.select_choice_weights(kb)
        return self

    @property
    def choice_weights(self) -> ChoiceWeights:
        """The weights the agent scores with now."""
        return ChoiceWeights(
            self.type_weight, self.object_weight, self.object_hops, self.node_weight
        )

    def select_choice_weights(
        self,
        kb: KnowledgeBase,
        priors: Sequence[str] | None = None,
        grid: Sequence[ChoiceWeights] | None = None,
    ) -> ChoiceSelection:
        """Select and adopt the choice weights by leave-one-out on the knowledge base's priors.

        See :func:`agents.choice_selection.leave_one_out`; a held-out prior is seen only by
        its task type and objects, and neither it nor its containing/contained templates are
        candidates.

        Args:
            kb: The knowledge base the agent was fitted on.
            priors: The priors to hold out (default: every template with an action sequence).
            grid: The settings to try (default :func:`agents.choice_selection.choice_grid`).

        Returns:
            The selection, also stored as :attr:`choice_selection`.

        Raises:
            ValueError: If the agent is not fitted.
        """
        self._require_fitted()

        def scorer(held_out: str, candidates: Sequence[str], weights: ChoiceWeights) -> list[float]:
            return self._scores(kb, held_out, candidates, weights, held_out=True)

        selection = leave_one_out(kb, scorer, priors, grid)
        chosen = selection.selected
        self.type_weight, self.object_weight = chosen.type_weight, chosen.object_weight
        self.object_hops, self.node_weight = chosen.object_hops, chosen.node_weight
        self.choice_selection, self.weights_source = selection, "selected"
        return selection

    def _set_index(self, names: Sequence[str]) -> None:
        self.names = tuple(names)
        self._ids = {name: i for i, name in enumerate(self.names)}
        with torch.no_grad():
            self._vectors = self.model.entity_vectors().detach().clone()
            self._unit = torch.nn.functional.normalize(self._vectors, dim=1)
        self._paths = {}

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

    def _unit_vector(self, name: str) -> Tensor | None:
        """The unit-length embedding of an entity (``None``: not in the fitted knowledge base)."""
        index = self._ids.get(name)
        return None if index is None else self._unit[index]

    def _neighbourhoods(self, kb: KnowledgeBase, name: str, hops: int) -> Paths:
        key = (name, hops)
        if key not in self._paths:
            self._paths[key] = relation_paths(kb, name, hops) if kb.has_entity(name) else {}
        return self._paths[key]

    def _task_distance(
        self, kb: KnowledgeBase, task: str, prior: str, held_out: bool = False
    ) -> float | None:
        """Distance of the tasks' relation neighbourhoods other than their objects.

        ``held_out``: ``task`` is a prior held out for validation, seen by its new-task edges
        (:func:`agents.choice_selection.held_out_edges`) only.
        """
        if held_out:
            reached: dict[tuple[str, ...], set[str]] = {}
            for relation, tail in held_out_edges(kb, task):
                reached.setdefault((relation,), set()).add(tail)
            view = {path: frozenset(members) for path, members in reached.items()}
        else:
            view = self._neighbourhoods(kb, task, 1)
        paths = {path: members for path, members in view.items() if path and path != ("object",)}
        prior_paths = self._neighbourhoods(kb, prior, 1)
        return neighbourhood_distance(paths, prior_paths, self._unit_vector)

    def _object_distance(self, kb: KnowledgeBase, task: str, prior: str, hops: int) -> float | None:
        """Mean neighbourhood distance of the two tasks' objects, paired role by role."""
        distances = []
        for new, old in zip(_task_objects(kb, task), _task_objects(kb, prior), strict=False):
            d = neighbourhood_distance(
                self._neighbourhoods(kb, new, hops),
                self._neighbourhoods(kb, old, hops),
                self._unit_vector,
            )
            if d is not None:
                distances.append(d)
        return sum(distances) / len(distances) if distances else None

    def scores(self, kb: KnowledgeBase, task: str, priors: Sequence[str]) -> list[float]:
        """Negative relation-aware embedding distance of each prior to ``task``.

        The distance is ``node_weight`` x the task nodes' distance + ``type_weight`` x their
        non-object neighbourhood distance + ``object_weight`` x their objects' neighbourhood
        distance, all on unit-length embeddings; a term that cannot be computed (a task not in
        the knowledge base) is left out.

        Raises:
            ValueError: If the agent is not fitted, a prior is unknown to it, or the task
                has neither an embedding nor objects with one.
        """
        return self._scores(kb, task, priors, self.choice_weights)

    def _scores(
        self,
        kb: KnowledgeBase,
        task: str,
        priors: Sequence[str],
        weights: ChoiceWeights,
        held_out: bool = False,
    ) -> list[float]:
        """The scores of :meth:`scores` under ``weights`` (``held_out``: see _task_distance)."""
        self._require_fitted()
        for prior in priors:
            self.embedding(prior)  # unknown priors raise here
        known = task in self._ids
        if not known and not any(o in self._ids for o in _task_objects(kb, task)):
            raise ValueError(
                f"{self.name}: new task {task!r} has no embedding and no objects with one; add "
                "it (with its 'object' edges) to the knowledge base before fitting"
            )
        out = []
        for prior in priors:
            distance = 0.0
            if known and weights.node_weight > 0:
                gap = self._unit_vector(task) - self._unit_vector(prior)
                distance += weights.node_weight * float(gap.norm())
            if weights.type_weight > 0:
                value = self._task_distance(kb, task, prior, held_out)
                if value is not None:
                    distance += weights.type_weight * value
            if weights.object_weight > 0:
                value = self._object_distance(kb, task, prior, weights.object_hops)
                if value is not None:
                    distance += weights.object_weight * value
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
    def load(cls, path: str | Path, **weights: float) -> EmbeddingAgent:
        """Load an agent saved by :meth:`save` (``weights``: the constructor's score weights).

        No knowledge base is at hand, so nothing is selected: without ``weights`` the defaults
        apply until :meth:`select_choice_weights` is called.

        Raises:
            ValueError: If the file is not a checkpoint or holds no entity names.
        """
        model, info = load_checkpoint(path)
        if not info.get("entity_names"):
            raise ValueError(f"{path}: the checkpoint holds no entity names")
        agent = cls(str(info["name"]), info["config"], **weights)
        agent.model = model
        agent._set_index(info["entity_names"])
        return agent

"""Knowledge fusion from an external knowledge base (paper, sections 4.3 and 5.1).

1. **String matching** (:func:`kg.update.external.retrieve`): every object, agent and location
   of the knowledge base is looked up (capitalised, redirects followed); the ``hypernym``,
   ``ingredient`` and ``typeof`` facts of the resources found become candidates.
2. **Alignment** for the names string matching missed (:class:`Aligner`): each is aligned to
   its most similar found name when the similarity passes the threshold (LINE-BFS distance,
   string similarity, their combination, or the knowledge aligner over WordNet, the names'
   heads and the knowledge base's descriptions, :mod:`kg.update.alignment`), and the facts of that
   name's resource become candidates for it ("knowledge fusion is realised by retrieving the
   neighbours of similar entities").
3. **One write** through :func:`kg.update.update`: validated against the schema, all or
   nothing, each triple's provenance (endpoint, resource, the external statement, how the
   name was matched) kept in the store.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from importlib import resources
from typing import TYPE_CHECKING, Any

from kg.embedding.line_bfs import LineBFSConfig
from kg.schema import Layer
from kg.store.base import KnowledgeBase, Triple
from kg.update.alignment.scorers import METHODS, combine, line_bfs_scores, string_scores
from kg.update.alignment.task import AlignmentError, AlignmentTask
from kg.update.candidates import Candidate, Provenance
from kg.update.external import (
    DBR,
    FUSED_RELATIONS,
    OBJECT_SUFFIXES,
    Retrieved,
    SparqlSource,
    entity_name,
    known_names,
    retrieve,
)
from kg.update.write import UpdateResult, update

if TYPE_CHECKING:
    from kg.update.alignment.knowledge import KnowledgeModel

#: Defaults of the alignment step, chosen on the gold set's dev rows by
#: ``skillkg bench alignment`` (``fusion_defaults`` in results/alignment/alignment.json: the
#: method of the best dev F1, its string weight and LINE-BFS depth, its mean threshold).
DEFAULT_METHOD = "knowledge"
#: String weight and threshold of ``combined`` (``knowledge`` has its model's threshold).
DEFAULT_WEIGHT = 0.2
DEFAULT_THRESHOLD = 0.5
DEFAULT_LINE_BFS = LineBFSConfig(dim=256, depth=2, samples=2_000_000)
#: Every alignment method of fusion.
ALIGNERS: tuple[str, ...] = (*METHODS, "knowledge")
#: The knowledge aligner's model fusion uses (package data of :mod:`kg.update.alignment`):
#: ``fusion_defaults.model`` of results/alignment/alignment.json, fitted on the gold dev rows.
KNOWLEDGE_MODEL = "knowledge_model.json"


@functools.cache
def default_knowledge_model() -> KnowledgeModel:
    """The packaged knowledge model (fitted and selected on the gold set's dev rows only)."""
    from kg.update.alignment.knowledge import KnowledgeModel

    text = resources.files("kg.update.alignment").joinpath("data", KNOWLEDGE_MODEL).read_text()
    return KnowledgeModel.from_dict(json.loads(text)["model"])


@dataclass(frozen=True)
class Aligner:
    """The alignment rule of fusion: a method, its weight and the threshold (paper eq. 7).

    Attributes:
        method: ``string``, ``line-bfs``, ``combined`` or ``knowledge``.
        threshold: Similarity a query's best candidate must reach (``line-bfs``: a distance
            below ``(1 - threshold) * D_max``); ``None``: the model's for ``knowledge``,
            :data:`DEFAULT_THRESHOLD` for the others.
        weight: String weight of ``combined``.
        config: LINE-BFS hyperparameters.
        seed: LINE-BFS seed.
        model: The model of ``knowledge`` (``None``: :func:`default_knowledge_model`).
    """

    method: str = DEFAULT_METHOD
    threshold: float | None = None
    weight: float = DEFAULT_WEIGHT
    config: LineBFSConfig = field(default_factory=lambda: DEFAULT_LINE_BFS)
    seed: int = 0
    model: KnowledgeModel | None = None

    def __post_init__(self) -> None:
        if self.method not in ALIGNERS:
            raise AlignmentError(f"unknown alignment method {self.method!r}; use {ALIGNERS}")
        if self.threshold is not None and not 0.0 <= self.threshold <= 1.0:
            raise AlignmentError(f"threshold must lie in [0, 1], got {self.threshold}")

    @property
    def decision_threshold(self) -> float:
        """The threshold in use (:attr:`threshold`, else the method's default)."""
        if self.threshold is not None:
            return self.threshold
        if self.method == "knowledge":
            return (self.model or default_knowledge_model()).threshold
        return DEFAULT_THRESHOLD

    def align(self, task: AlignmentTask) -> list[tuple[str, str, float, bool]]:
        """``(query, best candidate, similarity, accepted)`` for every query of ``task``.

        Raises:
            WordNetError: ``knowledge`` and WordNet is not installed.
        """
        if self.method == "string":
            scores = string_scores(task)
        elif self.method == "knowledge":
            scores = self._knowledge(task)
        else:
            embedded = line_bfs_scores(task, self.config, self.seed, missing="zero")
            scores = (
                embedded
                if self.method == "line-bfs"
                else combine(string_scores(task), embedded, self.weight)
            )
        best, col = scores.similarity.max(dim=1)
        threshold = self.decision_threshold
        return [
            (q, task.candidates[int(c)], float(s), float(s) >= threshold)
            for q, c, s in zip(task.queries, col.tolist(), best.tolist(), strict=True)
        ]

    def _knowledge(self, task: AlignmentTask):
        from kg.update.alignment.knowledge import feature_matrices, knowledge_scores
        from kg.update.alignment.lexical import NameReader
        from kg.wordnet import load_wordnet

        model = self.model or default_knowledge_model()
        embedded = (
            line_bfs_scores(task, self.config, self.seed, missing="zero")
            if model.uses_line_bfs
            else None
        )
        features = feature_matrices(task, NameReader(load_wordnet()), embedded)
        return knowledge_scores(task, model, features)


@dataclass
class FusionPlan:
    """What fusion proposes, before the write.

    Attributes:
        candidates: The candidate triples with provenance.
        matched: Names string matching found -> their resource.
        missed: Names string matching missed, sorted.
        aligned: ``(query, candidate, similarity, accepted)`` of the alignment step.
    """

    candidates: list[Candidate]
    matched: dict[str, str]
    missed: list[str]
    aligned: list[tuple[str, str, float, bool]] = field(default_factory=list)

    def summary(self) -> dict[str, Any]:
        """Counts for reports and the CLI."""
        accepted = [a for a in self.aligned if a[3]]
        return {
            "names": len(self.matched) + len(self.missed),
            "string_matched": len(self.matched),
            "missed": len(self.missed),
            "aligned": len(accepted),
            "candidates": len(self.candidates),
            "alignments": [
                {"name": q, "aligned_to": c, "similarity": round(s, 4)} for q, c, s, _ in accepted
            ],
        }


def _local(iri: str) -> str:
    return "dbr:" + iri[len(DBR) :] if iri.startswith(DBR) else iri


def _facts(
    name: str, found: Retrieved, known: dict[str, str], source: str, extractor: str, note: str
) -> list[Candidate]:
    out = []
    for relation, obj, predicate in found.facts:
        tail = entity_name(obj, known)
        if tail == name:
            continue
        evidence = f"{note}<{found.resource}> <{predicate}> <{obj}>"
        provenance = Provenance(source, extractor, _local(found.resource or ""), evidence)
        out.append(Candidate(Triple(name, relation, tail), provenance))
    return out


def plan_fusion(
    kb: KnowledgeBase,
    source: SparqlSource,
    aligner: Aligner | None = None,
    names: Iterable[str] | None = None,
    relations: Sequence[str] = FUSED_RELATIONS,
) -> FusionPlan:
    """Retrieves, aligns what string matching missed, and returns the candidates.

    Args:
        kb: The knowledge base to fuse into.
        source: The external knowledge base.
        aligner: The alignment step (``None``: string matching only).
        names: Names to look up (default: every object, agent and location of ``kb``).
        relations: Relations kept.

    Raises:
        EndpointUnavailableError: The endpoint does not answer.
    """
    all_names = [e.name for e in kb.entities()]
    lookups = sorted(
        names if names is not None else (n for n in all_names if n.endswith(OBJECT_SUFFIXES))
    )
    found = retrieve(source, lookups, relations)
    known = known_names(all_names)
    matched = {n: r.resource for n, r in found.items() if r.resource is not None}
    missed = sorted(n for n, r in found.items() if r.resource is None)
    candidates: list[Candidate] = []
    for name in sorted(matched):
        how = "fusion.redirect" if found[name].redirected else "fusion.string"
        candidates += _facts(name, found[name], known, source.source, how, "")
    plan = FusionPlan(candidates, matched, missed)
    if aligner is None or not missed or not matched:
        return plan
    graph = [(t.head, t.relation, t.tail) for t in kb.triples()]
    graph += [(c.triple.head, c.triple.relation, c.triple.tail) for c in candidates]
    described = {e.name: e.description for e in kb.entities() if e.description}
    task = AlignmentTask(
        "fusion",
        tuple(graph),
        tuple(missed),
        tuple(sorted(matched)),
        descriptions={n: described[n] for n in (*missed, *matched) if n in described},
    )
    plan.aligned = aligner.align(task)
    extractor = f"fusion.alignment.{aligner.method}"
    for query, target, similarity, accepted in plan.aligned:
        if not accepted:
            continue
        note = f"{query} aligned to {target} (similarity {similarity:.3f}); "
        for c in _facts(query, found[target], known, source.source, extractor, note):
            candidates.append(Candidate(c.triple, c.provenance, confidence=similarity))
    return plan


def fuse(
    kb: KnowledgeBase,
    source: SparqlSource,
    aligner: Aligner | None = None,
    partial: bool = False,
    names: Iterable[str] | None = None,
) -> tuple[FusionPlan, UpdateResult]:
    """:func:`plan_fusion`, then one all-or-nothing write (new entities: objects only).

    Raises:
        UpdateRejectedError: Some candidates were rejected and ``partial`` is false; nothing
            was written.
        EndpointUnavailableError: The endpoint does not answer; nothing was written.
    """
    plan = plan_fusion(kb, source, aligner, names)
    result = update(kb, plan.candidates, create={Layer.OBJECT}, partial=partial)
    return plan, result

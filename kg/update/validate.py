"""Validation of candidates against the schema and the store, each rejection with its reason.

A candidate triple is accepted when

* its relation is one the schema knows (:data:`kg.schema.RELATIONS`);
* both ends are valid names (a known layer suffix) and either exist in the store, are proposed
  by an :class:`~kg.update.candidates.EntityCandidate`, or may be created from their name (the
  layers in ``create``);
* the layers of its ends fit the relation (:data:`SIGNATURES`: ``subject`` goes from an action
  to an agent, ``next`` between actions, ``typeof`` between static entities, ...);
* a hashed template action is ``instanceof`` its own concept (``pour_X1Y2Z3.a instanceof
  pour.a``), and ``next`` never links an action to itself;
* no entity it names exists in the store with another layer or knowledge type.

Triples already in the store are accepted as ``present`` (nothing to write). The checks read
the store twice (its entities and its triples), so validating a SkillKG-scale update costs two
queries, whatever the backend.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from kg.errors import SchemaError
from kg.schema import RELATION_IDS, RELATIONS, KnowledgeType, Layer, parse_name
from kg.store.base import Entity, KnowledgeBase, Triple
from kg.update.candidates import Candidate, EntityCandidate, Rejection

_STATIC = frozenset({Layer.OBJECT, Layer.AGENT, Layer.SCENE})
_ACTION = frozenset({Layer.ACTION})
_TASK = frozenset({Layer.TASK})
_SKILL = frozenset({Layer.SKILL})
_COMPLEMENT = ((_ACTION | _STATIC, _STATIC),)
_BETWEEN_STATIC = ((_STATIC, _STATIC),)

#: The (head layers, tail layers) alternatives each relation allows. Every triple of SkillKG,
#: SkillKG-meta and the make-drink knowledge fits (tested).
SIGNATURES: dict[str, tuple[tuple[frozenset[Layer], frozenset[Layer]], ...]] = {
    "instanceof": (
        *((frozenset({layer}), frozenset({layer})) for layer in Layer),
        (_TASK, _SKILL),
    ),
    "subject": ((_ACTION | _SKILL, frozenset({Layer.AGENT})),),
    "object": ((_ACTION | _TASK | _SKILL, _STATIC),),
    "next": ((_ACTION, _ACTION),),
    "contain": ((_TASK, _ACTION | _TASK), (_SKILL, _ACTION | _SKILL)),
    "start": ((_TASK | _SKILL, _ACTION),),
    "end": ((_TASK | _SKILL, _ACTION),),
    **{r: _COMPLEMENT for r in ("from", "into", "on", "with", "in", "beside", "under", "to")},
    **{r: _BETWEEN_STATIC for r in ("typeof", "hypernym", "ingredient", "category")},
    **{r: _BETWEEN_STATIC for r in ("form", "packaging", "material", "affords")},
    "executes": ((_ACTION, _ACTION),),
}

#: Layers whose entities an update may create from their names unless told otherwise.
ALL_LAYERS: frozenset[Layer] = frozenset(Layer)


@dataclass(frozen=True)
class Validation:
    """The outcome of :func:`validate`.

    Attributes:
        accepted: Candidate triples to write.
        present: Candidate triples the store already holds (nothing to write).
        entities: Entities to write: the accepted entity candidates, then those created from a
            triple's name (with the provenance of the first triple naming them).
        created: Names of the entities the write will create (new to the store).
        rejected: Every refused candidate with its reason.
    """

    accepted: tuple[Candidate, ...]
    present: tuple[Candidate, ...]
    entities: tuple[EntityCandidate, ...]
    created: frozenset[str]
    rejected: tuple[Rejection, ...]

    @property
    def ok(self) -> bool:
        """Whether nothing was rejected."""
        return not self.rejected


def signature_problem(relation: str, head: Layer, tail: Layer) -> str | None:
    """Why ``head --relation--> tail`` does not fit the relation's layers, or ``None``.

    Example:
        >>> signature_problem("subject", Layer.ACTION, Layer.OBJECT)
        "'subject' links action|skill to agent, not action to object"
    """
    allowed = SIGNATURES[relation]
    if any(head in heads and tail in tails for heads, tails in allowed):
        return None
    shown = "; ".join(
        f"{'|'.join(sorted(h.value for h in heads))} to {'|'.join(sorted(t.value for t in tails))}"
        for heads, tails in allowed[:3]
    )
    return f"{relation!r} links {shown}, not {head.value} to {tail.value}"


class _Names:
    """Resolves names to entities: stored, proposed, or created from the name."""

    def __init__(
        self,
        known: Mapping[str, Entity],
        proposed: Mapping[str, EntityCandidate],
        create: frozenset[Layer],
    ) -> None:
        self.known, self.proposed, self.create = known, proposed, create
        self.created: dict[str, EntityCandidate] = {}

    def resolve(self, name: str, candidate: Candidate) -> Entity | Rejection:
        if name in self.proposed:
            return self.proposed[name].entity
        if name in self.known:
            return self.known[name]
        if name in self.created:
            return self.created[name].entity
        try:
            entity = Entity.from_name(name)
        except (SchemaError, ValueError) as error:
            return _reject("bad_name", str(error), candidate)
        if entity.layer not in self.create:
            allowed = ", ".join(sorted(layer.value for layer in self.create)) or "none"
            return _reject(
                "new_entity_not_allowed",
                f"{name!r} is not in the knowledge base and this update may not create "
                f"{entity.layer.value} entities (allowed: {allowed}); use a name the knowledge "
                "base has, or allow new ones",
                candidate,
            )
        self.created[name] = EntityCandidate(entity, candidate.provenance)
        return entity


def _reject(code: str, reason: str, candidate: Candidate | EntityCandidate) -> Rejection:
    return Rejection(code, reason, candidate.provenance, candidate)


def _check_entity(
    candidate: EntityCandidate, known: Mapping[str, Entity], proposed: Mapping[str, Entity]
) -> Rejection | None:
    entity = candidate.entity
    previous = proposed.get(entity.name) or known.get(entity.name)
    if previous is not None and (previous.layer, previous.ktype) != (entity.layer, entity.ktype):
        return _reject(
            "type_conflict",
            f"{entity.name!r} is {previous.layer.value}/{previous.ktype.value} "
            f"{'in this update' if entity.name in proposed else 'in the knowledge base'}, "
            f"not {entity.layer.value}/{entity.ktype.value}",
            candidate,
        )
    return None


def _check_triple(candidate: Candidate, names: _Names) -> Rejection | None:
    triple = candidate.triple
    if triple.relation not in RELATION_IDS:
        return _reject(
            "unknown_relation",
            f"unknown relation {triple.relation!r}; known relations: {', '.join(RELATIONS)}",
            candidate,
        )
    ends = []
    for name in (triple.head, triple.tail):
        if not isinstance(name, str) or not name:
            return _reject(
                "bad_name", f"entity name must be a non-empty string: {name!r}", candidate
            )
        resolved = names.resolve(name, candidate)
        if isinstance(resolved, Rejection):
            return resolved
        ends.append(resolved)
    head, tail = ends
    problem = signature_problem(triple.relation, head.layer, tail.layer)
    if problem:
        return _reject("layer_mismatch", problem, candidate)
    if triple.relation == "next" and triple.head == triple.tail:
        return _reject("self_loop", f"{triple.head!r} cannot be next to itself", candidate)
    if triple.relation == "instanceof" and head.layer is Layer.ACTION:
        parsed = parse_name(head.name)
        if parsed.identifier is not None and tail.name != parsed.concept:
            return _reject(
                "concept_mismatch",
                f"template action {head.name!r} must be instanceof {parsed.concept!r} "
                f"(its own concept), not {tail.name!r}",
                candidate,
            )
        if tail.ktype is not KnowledgeType.ONTOLOGY and head.ktype is KnowledgeType.TEMPLATE:
            return _reject("concept_mismatch", f"{tail.name!r} is not an action concept", candidate)
    return None


def validate(
    kb: KnowledgeBase,
    candidates: Iterable[Candidate],
    entities: Iterable[EntityCandidate] = (),
    create: Iterable[Layer] | None = None,
) -> Validation:
    """Check candidates against the schema and the store's content; nothing is written.

    Args:
        kb: The store the update is for.
        candidates: Candidate triples.
        entities: Candidate entities (new ones, or descriptions/properties for stored ones).
        create: Layers whose new entities may be created from a triple's name (all when
            ``None``; e.g. ``{Layer.TASK, Layer.ACTION}`` to accept only names of objects,
            agents and places the store already has).

    Returns:
        What to write and what was rejected, with reasons.
    """
    candidates = list(candidates)
    entity_candidates = list(entities)
    allowed = ALL_LAYERS if create is None else frozenset(create)
    known = {entity.name: entity for entity in kb.entities()}
    stored = set(kb.triples()) if candidates else set()
    rejected: list[Rejection] = []
    proposed: dict[str, EntityCandidate] = {}
    for candidate in entity_candidates:
        if not isinstance(candidate, EntityCandidate):
            raise TypeError(f"expected an EntityCandidate, got {type(candidate).__name__}")
        problem = _check_entity(candidate, known, {n: c.entity for n, c in proposed.items()})
        if problem is not None:
            rejected.append(problem)
        else:
            proposed[candidate.entity.name] = candidate
    names = _Names(known, proposed, allowed)
    accepted: list[Candidate] = []
    present: list[Candidate] = []
    seen: set[Triple] = set()
    for candidate in candidates:
        if not isinstance(candidate, Candidate):
            raise TypeError(f"expected a Candidate, got {type(candidate).__name__}")
        problem = _check_triple(candidate, names)
        if problem is not None:
            rejected.append(problem)
        elif candidate.triple in stored:
            present.append(candidate)
        elif candidate.triple not in seen:
            seen.add(candidate.triple)
            accepted.append(candidate)
    used = {t.triple.head for t in accepted} | {t.triple.tail for t in accepted}
    implicit = [c for name, c in names.created.items() if name in used]
    created = {c.entity.name for c in (*proposed.values(), *implicit)} - set(known)
    return Validation(
        accepted=tuple(accepted),
        present=tuple(present),
        entities=tuple(proposed.values()) + tuple(implicit),
        created=frozenset(created),
        rejected=tuple(rejected),
    )


def check_triples(triples: Sequence[Triple], kb: KnowledgeBase) -> list[str]:
    """The signature problems of stored triples (an empty list when all fit the schema)."""
    layers = {entity.name: entity.layer for entity in kb.entities()}
    problems = []
    for t in triples:
        problem = signature_problem(t.relation, layers[t.head], layers[t.tail])
        if problem:
            problems.append(f"({t.head}, {t.relation}, {t.tail}): {problem}")
    return problems

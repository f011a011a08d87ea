"""The knowledge-base interface that every backend implements.

A backend stores typed entities (:class:`Entity`) and directed, labelled triples
(:class:`Triple`) and answers the queries the rest of the project needs: neighbours, k-hop
subgraphs, shortest paths, the templates of a task or skill, the ordered action sequence of a
template, and the instance layer (logged executions).

Writes are all-or-nothing: :meth:`KnowledgeBase.add` validates the whole batch before it changes
anything, so a failed write leaves the store as it was. Every query returns its answer in a
deterministic order, so two backends holding the same knowledge give identical answers.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Collection, Iterable, Mapping, Sequence

from kg.errors import StoreError
from kg.schema import (
    COMPLEMENT_RELATIONS,
    KnowledgeType,
    Layer,
    check_relation,
    parse_name,
)
from kg.store import instances as _instances
from kg.store.records import (
    DIRECTIONS,
    OUTCOME_PREFIX,
    PARAM_PREFIX,
    ActionStep,
    Direction,
    Entity,
    InstanceRecord,
    KBStats,
    PropertyValue,
    Scalar,
    Subgraph,
    Triple,
    check_direction,
    check_properties,
    instance_identifier,
    json_value,
    merged,
    signatures,
    utc_now,
)
from kg.store.validate import validate_batch

__all__ = [
    "DIRECTIONS",
    "OUTCOME_PREFIX",
    "PARAM_PREFIX",
    "ActionStep",
    "Direction",
    "Entity",
    "InstanceRecord",
    "KBStats",
    "KnowledgeBase",
    "PropertyValue",
    "Scalar",
    "Subgraph",
    "Triple",
    "check_direction",
    "check_properties",
    "instance_identifier",
    "json_value",
    "merged",
    "signatures",
    "utc_now",
    "validate_batch",
]


class KnowledgeBase(ABC):
    """The knowledge-base interface: one set of methods, several backends.

    Subclasses implement the storage primitives (:meth:`add`, :meth:`get_entity`, the
    queries); the instance layer and the action sequence are built on them here so that every
    backend logs and orders the same way. Backends may override any query with a faster
    native form, provided the answer is the same.
    """

    # ----------------------------------------------------------------- writes
    @abstractmethod
    def add(
        self,
        entities: Iterable[Entity] = (),
        triples: Iterable[Triple] = (),
        *,
        new: Collection[str] = (),
    ) -> None:
        """Add entities and triples in one all-or-nothing write.

        An entity already present must have the same layer and knowledge type; its
        properties are updated and a non-empty description replaces the old one. A triple
        already present is ignored (the store holds a set of triples). Every triple's ends
        must exist after the write and its relation must be known to the schema.

        Args:
            entities: Entities to add or update.
            triples: Triples to add.
            new: Names of batch entities that must not exist before the write (what logging
                an instance creates); a concurrent writer that created one first makes this
                write fail, it never merges into the other's entity.

        Raises:
            EntityExistsError: If an entity of ``new`` exists; nothing is written then.
            StoreError: If any entity or triple is invalid; nothing is written then.
        """

    def fill_if_empty(self, entities: Iterable[Entity], triples: Iterable[Triple]) -> bool:
        """Write a whole knowledge base into an empty store, once.

        The first fill of a shared store (a file, a Neo4j namespace) may be attempted by
        several processes at once: backends shared between processes make the check and the
        write one atomic step (a lock held until the write commits), so exactly one caller
        writes and the others, once it has committed, find the work done.

        Returns:
            Whether this call wrote (``False``: the store held something already).

        Raises:
            StoreError: If the batch is invalid (see :meth:`add`); nothing is written then.
        """
        if not self.is_empty():
            return False
        self.add(entities, triples)
        return True

    def is_empty(self) -> bool:
        """Whether the store holds no entity."""
        return self.stats().entities == 0

    def add_entities(self, entities: Iterable[Entity]) -> None:
        """Add or update entities (see :meth:`add`)."""
        self.add(entities=entities)

    def add_triples(self, triples: Iterable[Triple]) -> None:
        """Add triples between existing entities (see :meth:`add`)."""
        self.add(triples=triples)

    def close(self) -> None:  # noqa: B027 - optional hook, most backends need nothing
        """Release the backend's resources (connections, files)."""

    def __enter__(self) -> KnowledgeBase:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --------------------------------------------------------------- entities
    @abstractmethod
    def has_entity(self, name: str) -> bool:
        """Whether the store holds an entity of that name."""

    @abstractmethod
    def get_entity(self, name: str) -> Entity:
        """Return an entity.

        Raises:
            UnknownEntityError: If there is none of that name.
        """

    @abstractmethod
    def entities(
        self, layer: Layer | None = None, ktype: KnowledgeType | None = None
    ) -> list[Entity]:
        """Return the entities, optionally of one layer and/or knowledge type, sorted by name."""

    @abstractmethod
    def triples(self, relation: str | None = None) -> list[Triple]:
        """Return the triples, optionally of one relation, sorted."""

    @abstractmethod
    def stats(self) -> KBStats:
        """Return counts per layer, knowledge type and relation."""

    # ---------------------------------------------------------------- queries
    @abstractmethod
    def neighbours(
        self, name: str, relation: str | None = None, direction: Direction = "out"
    ) -> list[str]:
        """Return the distinct neighbours of an entity, sorted.

        Args:
            name: The entity.
            relation: Only edges of this relation, or all relations.
            direction: ``out`` (name is the head), ``in`` (name is the tail) or ``both``.

        Raises:
            UnknownEntityError: If the entity is unknown.
            StoreError: If the relation or direction is unknown.
        """

    def follow(self, name: str, relations: Sequence[str]) -> list[str]:
        """Return the entities reached from ``name`` along a relation path (out-edges), sorted.

        This is the path query of the query benchmark: ``follow("Make_Coffee_a.t",
        ["start", "next", "object"])`` gives the object of the second action.

        Raises:
            UnknownEntityError: If the start entity is unknown.
            StoreError: If a relation is unknown.
        """
        self.get_entity(name)
        for relation in relations:
            check_relation(relation)
        frontier = {name}
        for relation in relations:
            frontier = {t for node in frontier for t in self.neighbours(node, relation)}
        return sorted(frontier)

    @abstractmethod
    def k_hop(
        self, name: str, k: int, direction: Direction = "both", instances: bool = True
    ) -> Subgraph:
        """Return the entities within ``k`` hops of ``name`` and the triples among them.

        Args:
            name: The center entity.
            k: The number of hops (0 gives the entity alone).
            direction: Which edges to follow (``both`` ignores their direction).
            instances: Walk the instance layer too. ``False`` leaves out every entity of
                knowledge type instance (except the center itself), so that the answer does
                not grow with the logged executions and costs the same however many there
                are.
        """

    @abstractmethod
    def shortest_path(self, source: str, target: str, directed: bool = False) -> list[str] | None:
        """Return a shortest path from ``source`` to ``target`` as a list of entity names.

        Among several shortest paths the lexicographically smallest sequence of names is
        returned, so that every backend gives the same path. ``None`` if there is no path.

        Args:
            source: Start entity.
            target: End entity.
            directed: Follow edges only from head to tail; otherwise in both directions.
        """

    def shortest_path_length(self, source: str, target: str, directed: bool = False) -> int | None:
        """Return the number of edges on a shortest path, or ``None`` if there is none."""
        path = self.shortest_path(source, target, directed=directed)
        return None if path is None else len(path) - 1

    # ------------------------------------------------------ templates, actions
    def templates(self, concept: str) -> list[str]:
        """Return the templates of a task or skill, sorted.

        These are the template entities linked to ``concept`` by ``instanceof``, and the entity
        itself when it is a template that owns an action sequence (as SkillKG's tasks do).

        Raises:
            UnknownEntityError: If the concept is unknown.
            StoreError: If it is not a task or skill.
        """
        entity = self.get_entity(concept)
        if entity.layer not in (Layer.TASK, Layer.SKILL):
            raise StoreError(f"{concept!r} is a {entity.layer.value}, not a task or skill")
        found = {
            name
            for name in self.neighbours(concept, "instanceof", direction="in")
            if self.get_entity(name).ktype is KnowledgeType.TEMPLATE
        }
        if entity.ktype is KnowledgeType.TEMPLATE and self.neighbours(concept, "start"):
            found.add(concept)
        return sorted(found)

    def action_sequence(self, template: str) -> list[ActionStep]:
        r"""Return the ordered action sequence of a template or instance.

        The sequence starts at the ``start`` action and follows ``next`` edges among the
        actions the template ``contain``\\ s (a task may also contain sub-tasks, which are
        skipped), stopping at the ``end`` action or when no unvisited action follows. Where
        ``next`` branches, the smallest name is taken, so the answer is deterministic.

        Raises:
            UnknownEntityError: If the template is unknown.
            StoreError: If it has no ``start`` action.
        """
        self.get_entity(template)
        starts = self.neighbours(template, "start")
        if not starts:
            raise StoreError(f"{template!r} has no 'start' action: it is not a template")
        contained = set(self.neighbours(template, "contain")) | set(starts)
        ends = set(self.neighbours(template, "end"))
        order: list[str] = []
        current: str | None = starts[0]
        while current is not None and current not in order:
            order.append(current)
            if current in ends:
                break
            following = [
                name
                for name in self.neighbours(current, "next")
                if name in contained and name not in order
            ]
            current = following[0] if following else None
        return [self.action_step(name) for name in order]

    def action_step(self, action: str) -> ActionStep:
        """Describe one action: its concept, subject, object and object complements."""
        out = self.out_edges(action)
        concepts = sorted(t for r, t in out if r == "instanceof")
        subjects = sorted(t for r, t in out if r == "subject")
        objects = sorted(t for r, t in out if r == "object")
        complements = tuple(sorted((r, t) for r, t in out if r in COMPLEMENT_RELATIONS))
        parsed = parse_name(action)
        concept = concepts[0] if concepts else parsed.concept
        return ActionStep(
            name=action,
            concept=concept,
            subject=subjects[0] if subjects else None,
            object=objects[0] if objects else None,
            complements=complements,
        )

    @abstractmethod
    def out_edges(self, name: str) -> list[tuple[str, str]]:
        """Return ``(relation, tail)`` pairs of the edges leaving ``name``, sorted."""

    # --------------------------------------------------------------- instances
    def add_instance(
        self,
        template: str,
        parameters: Mapping[str, PropertyValue],
        outcome: Mapping[str, PropertyValue],
        timestamp: str | None = None,
    ) -> InstanceRecord:
        """Log one execution of a template in the instance layer (:mod:`kg.store.instances`).

        Creates an instance entity (knowledge type ``instance``, same layer as the template)
        linked to the template by ``instanceof`` and holding the parameters and outcome as
        properties (``param.*``, ``outcome.*``), and one instance action per template action,
        each linked to its template action by ``executes`` and carrying the template action's
        subject, object, complements and order. Everything is written in one all-or-nothing
        write whose entities must all be new, so concurrent writers never merge two
        executions into one; the cost does not depend on how many are logged already.

        Args:
            template: The executed template.
            parameters: Execution parameters.
            outcome: The outcome, e.g. ``{"success": True}``.
            timestamp: ISO-8601 time; now (UTC) when omitted.

        Returns:
            The logged instance.

        Raises:
            UnknownEntityError: If the template is unknown.
            StoreError: If it is not a template (or has no action sequence), or a value cannot
                be stored.
        """
        return _instances.log_instance(self, template, parameters, outcome, timestamp)

    def instances(self, template: str) -> list[InstanceRecord]:
        """Return the logged executions of a template, oldest first (ties by name).

        Raises:
            UnknownEntityError: If the template is unknown.
        """
        return _instances.instance_records(self, template)

    def _record(self, name: str) -> InstanceRecord:
        return _instances.instance_record(self, name)

    def _generation(self) -> object | None:
        """A token that changes whenever a write may change stored knowledge, or ``None``.

        Writes that only add new entities (logging an instance) keep it. Backends that give
        one let :meth:`instance_pattern` reuse an action sequence until the token changes;
        ``None`` (the default) means read it every time.
        """
        return None

    def instance_pattern(self, template: str) -> _instances.InstancePattern:
        """What logging an execution of ``template`` writes, less the names and values.

        Cached while :meth:`_generation` holds, so that logging reads nothing of the template
        (a walk of its action sequence otherwise) per logged execution.

        Raises:
            UnknownEntityError: If the template is unknown.
            StoreError: If it is not a template, or has no action sequence.
        """
        token = self._generation()
        cache: dict[str, tuple[object, _instances.InstancePattern]] = self.__dict__.setdefault(
            "_pattern_cache", {}
        )
        hit = cache.get(template)
        if token is not None and hit is not None and hit[0] == token:
            return hit[1]
        entity = self.get_entity(template)
        if entity.ktype is not KnowledgeType.TEMPLATE:
            raise StoreError(f"{template!r} is a {entity.ktype.value}, not a template")
        pattern = _instances.InstancePattern.of(entity, self.action_sequence(template))
        if token is not None:
            cache[template] = (token, pattern)
        return pattern

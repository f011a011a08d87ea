"""An RDF/OWL backend (rdflib), the KnowRob-like baseline of the query benchmark.

The knowledge is an OWL graph, as KnowRob keeps its knowledge:

* an ontology header declares one ``owl:Class`` per layer (subclasses of ``kgs:Entity``) and
  per knowledge type, one ``owl:ObjectProperty`` per relation and one ``owl:DatatypeProperty``
  per entity property key in use;
* every entity is an ``owl:NamedIndividual`` ``kge:<percent-encoded name>`` typed with its
  layer class and its knowledge-type class, its description an ``rdfs:comment``;
* every triple is an object-property assertion ``kge:head kgr:<relation> kge:tail``;
* entity properties are typed literals (``xsd:string``, ``xsd:integer``, ``xsd:double``,
  ``xsd:boolean``); lists are JSON text of datatype ``kgs:JSONList``.

:meth:`RdfStore.follow` is one SPARQL query with a property path
(``SELECT DISTINCT ?x WHERE { ?start kgr:start/kgr:next/kgr:object ?x }``, the start bound as
a parameter); the other queries walk the graph's indexes. The answers equal the embedded
store's, so the store also runs the contract suite.
"""

from __future__ import annotations

import json
from collections import Counter, deque
from collections.abc import Collection, Iterable, Iterator, Sequence
from functools import lru_cache
from pathlib import Path
from urllib.parse import quote, unquote

from rdflib import OWL, RDF, RDFS, XSD, Graph, Literal, Namespace, URIRef
from rdflib.plugins.sparql import prepareQuery
from rdflib.plugins.sparql.sparql import Query

from kg.errors import StoreError, UnknownEntityError
from kg.schema import RELATIONS, KnowledgeType, Layer, check_relation
from kg.store.base import (
    Direction,
    Entity,
    KBStats,
    KnowledgeBase,
    PropertyValue,
    Subgraph,
    Triple,
    check_direction,
    merged,
    validate_batch,
)
from kg.store.search import bfs_hops, unwind_path

ONTOLOGY = URIRef("urn:skillkg-gym:kg")
KGS = Namespace("urn:skillkg-gym:schema#")
KGR = Namespace("urn:skillkg-gym:relation#")
KGP = Namespace("urn:skillkg-gym:property#")
KGE = Namespace("urn:skillkg-gym:entity#")
JSON_LIST = KGS.JSONList

LAYER_CLASSES: dict[Layer, URIRef] = {layer: KGS[layer.value.capitalize()] for layer in Layer}
KTYPE_CLASSES: dict[KnowledgeType, URIRef] = {
    ktype: KGS[ktype.value.capitalize()] for ktype in KnowledgeType
}
_LAYER_OF = {uri: layer for layer, uri in LAYER_CLASSES.items()}
_KTYPE_OF = {uri: ktype for ktype, uri in KTYPE_CLASSES.items()}
_RELATION_OF = {KGR[relation]: relation for relation in RELATIONS}


def entity_uri(name: str) -> URIRef:
    """The IRI of an entity: its name percent-encoded into the entity namespace."""
    return KGE[quote(name, safe="")]


def entity_name(uri: URIRef) -> str:
    """The entity name of an IRI made by :func:`entity_uri`."""
    return unquote(str(uri)[len(str(KGE)) :])


def follow_text(relations: Sequence[str]) -> str:
    """The SPARQL text of a path query from ``?start`` (relations checked by the caller).

    Example:
        >>> follow_text(["start", "next"])
        'SELECT DISTINCT ?x WHERE { ?start kgr:start/kgr:next ?x }'
    """
    path = "/".join(f"kgr:{relation}" for relation in relations)
    return f"SELECT DISTINCT ?x WHERE {{ ?start {path} ?x }}"


@lru_cache(maxsize=4096)
def follow_query(relations: tuple[str, ...]) -> Query:
    """The parsed and algebra-translated path query, cached per relation path."""
    return prepareQuery(follow_text(relations), initNs={"kgr": KGR})


class RdfStore(KnowledgeBase):
    """A knowledge base held in an rdflib :class:`~rdflib.Graph` as OWL individuals.

    Args:
        prepared: Parse each distinct path query once and reuse it (as a client with
            prepared statements would); when false, every :meth:`follow` sends SPARQL text
            that rdflib parses and translates anew.
    """

    def __init__(self, prepared: bool = True) -> None:
        self.prepared = prepared
        self.graph = Graph()
        self.graph.bind("kgs", KGS)
        self.graph.bind("kgr", KGR)
        self.graph.bind("kgp", KGP)
        self.graph.bind("kge", KGE)
        self._header()

    @classmethod
    def from_knowledge_base(cls, source: KnowledgeBase, prepared: bool = True) -> RdfStore:
        """Copy another store (e.g. a loaded :class:`~kg.store.memory.MemoryStore`)."""
        store = cls(prepared=prepared)
        store.add(source.entities(), source.triples())
        return store

    def serialize(self, path: str | Path, fmt: str = "turtle") -> Path:
        """Write the ontology and its individuals to a file (``turtle``, ``xml``, ...)."""
        path = Path(path)
        self.graph.serialize(destination=path, format=fmt)
        return path

    @classmethod
    def load(cls, path: str | Path, fmt: str | None = None, prepared: bool = True) -> RdfStore:
        """Read a graph written by :meth:`serialize` (held in memory; writes are not saved).

        Args:
            path: The file.
            fmt: Its RDF format; guessed from the suffix when omitted (``.ttl`` turtle,
                ``.nt``, ``.n3``, ``.rdf``/``.owl``/``.xml`` RDF/XML, ``.jsonld``).
            prepared: See the class.

        Raises:
            StoreError: If the file is missing, does not parse, or is not a SkillKG-Gym graph.
        """
        from rdflib.util import guess_format

        path = Path(path)
        if not path.is_file():
            raise StoreError(f"RDF file {path} does not exist (write one with serialize())")
        fmt = fmt or guess_format(str(path)) or "turtle"
        graph = Graph()
        try:
            graph.parse(path, format=fmt)
        except Exception as error:  # rdflib raises many parser-specific types
            raise StoreError(f"cannot read {path} as RDF ({fmt}): {error}") from None
        if (ONTOLOGY, RDF.type, OWL.Ontology) not in graph:
            raise StoreError(f"{path} is not a SkillKG-Gym knowledge graph (no {ONTOLOGY})")
        store = cls(prepared=prepared)
        store.graph += graph
        return store

    def _header(self) -> None:
        g = self.graph
        g.add((ONTOLOGY, RDF.type, OWL.Ontology))
        g.add((ONTOLOGY, RDFS.label, Literal("SkillKG-Gym manipulation knowledge")))
        g.add((KGS.Entity, RDF.type, OWL.Class))
        for uri in LAYER_CLASSES.values():
            g.add((uri, RDF.type, OWL.Class))
            g.add((uri, RDFS.subClassOf, KGS.Entity))
        for uri in KTYPE_CLASSES.values():
            g.add((uri, RDF.type, OWL.Class))
        for relation in RELATIONS:
            g.add((KGR[relation], RDF.type, OWL.ObjectProperty))
            g.add((KGR[relation], RDFS.label, Literal(relation)))
        g.add((JSON_LIST, RDF.type, RDFS.Datatype))

    # ----------------------------------------------------------------- writes
    def add(
        self,
        entities: Iterable[Entity] = (),
        triples: Iterable[Triple] = (),
        *,
        new: Collection[str] = (),
    ) -> None:
        """Add entities and triples in one all-or-nothing write (see the interface)."""
        entities, triples = list(entities), list(triples)
        validate_batch(self, entities, triples, new=new)
        final: dict[str, Entity] = {}  # merged in batch order, as the embedded store does
        for entity in entities:
            previous = final.get(entity.name)
            if previous is None and self.has_entity(entity.name):
                previous = self.get_entity(entity.name)
            final[entity.name] = merged(previous, entity)
        encoded = [
            (e, [(KGP[quote(k, safe="")], _literal(v)) for k, v in e.properties.items()])
            for e in final.values()
        ]
        g = self.graph
        for entity, properties in encoded:
            subject = entity_uri(entity.name)
            g.add((subject, RDF.type, OWL.NamedIndividual))
            g.add((subject, RDF.type, LAYER_CLASSES[entity.layer]))
            g.add((subject, RDF.type, KTYPE_CLASSES[entity.ktype]))
            g.set((subject, RDFS.label, Literal(entity.name)))
            if entity.description:
                g.set((subject, RDFS.comment, Literal(entity.description)))
            for predicate, literal in properties:
                g.add((predicate, RDF.type, OWL.DatatypeProperty))
                g.set((subject, predicate, literal))
        for triple in triples:
            g.add((entity_uri(triple.head), KGR[triple.relation], entity_uri(triple.tail)))

    # --------------------------------------------------------------- entities
    def has_entity(self, name: str) -> bool:
        """Whether the graph holds an individual of that name."""
        return (entity_uri(name), RDF.type, OWL.NamedIndividual) in self.graph

    def get_entity(self, name: str) -> Entity:
        """Return an entity, or raise :class:`UnknownEntityError`."""
        subject = entity_uri(name)
        if (subject, RDF.type, OWL.NamedIndividual) not in self.graph:
            raise UnknownEntityError(name)
        layer = ktype = None
        description = ""
        properties: dict[str, PropertyValue] = {}
        for predicate, value in self.graph.predicate_objects(subject):
            if predicate == RDF.type:
                layer = _LAYER_OF.get(value, layer)  # type: ignore[arg-type]
                ktype = _KTYPE_OF.get(value, ktype)  # type: ignore[arg-type]
            elif predicate == RDFS.comment:
                description = str(value)
            elif isinstance(predicate, URIRef) and predicate.startswith(KGP):
                properties[unquote(predicate[len(KGP) :])] = _value(value)  # type: ignore[arg-type]
        if layer is None or ktype is None:
            raise StoreError(f"individual {subject} has no layer or knowledge-type class")
        return Entity(name, layer, ktype, description, properties)

    def entities(
        self, layer: Layer | None = None, ktype: KnowledgeType | None = None
    ) -> list[Entity]:
        """Return the entities, optionally of one layer and/or knowledge type, sorted."""
        names = sorted(self._names())
        found = [self.get_entity(name) for name in names]
        return [
            e
            for e in found
            if (layer is None or e.layer is layer) and (ktype is None or e.ktype is ktype)
        ]

    def triples(self, relation: str | None = None) -> list[Triple]:
        """Return the triples, optionally of one relation, sorted."""
        if relation is not None:
            check_relation(relation)
        return sorted(self._triples(relation))

    def stats(self) -> KBStats:
        """Return counts per layer, knowledge type and relation."""
        kinds = Counter((e.layer.value, e.ktype.value) for e in self.entities())
        relations = Counter(t.relation for t in self._triples(None))
        return KBStats.count(((*kind, n) for kind, n in kinds.items()), relations)

    # ---------------------------------------------------------------- queries
    def neighbours(
        self, name: str, relation: str | None = None, direction: Direction = "out"
    ) -> list[str]:
        """Return the distinct neighbours of an entity, sorted (see the interface)."""
        self._require(name)
        check_direction(direction)
        if relation is not None:
            check_relation(relation)
        return sorted(set(self._adjacent(name, direction, relation)))

    def out_edges(self, name: str) -> list[tuple[str, str]]:
        """Return ``(relation, tail)`` pairs of the edges leaving ``name``, sorted."""
        subject = self._require(name)
        return sorted(
            (_RELATION_OF[p], entity_name(o))  # type: ignore[arg-type]
            for p, o in self.graph.predicate_objects(subject)
            if p in _RELATION_OF
        )

    def follow(self, name: str, relations: Sequence[str]) -> list[str]:
        """Return the entities reached along a relation path: one SPARQL property-path query."""
        start = self._require(name)
        relations = tuple(check_relation(relation) for relation in relations)
        if not relations:
            return [name]
        query = follow_query(relations) if self.prepared else follow_text(relations)
        rows = self.graph.query(query, initNs={"kgr": KGR}, initBindings={"start": start})
        return sorted(entity_name(row[0]) for row in rows)  # type: ignore[index]

    def k_hop(
        self, name: str, k: int, direction: Direction = "both", instances: bool = True
    ) -> Subgraph:
        """Return the entities within ``k`` hops of ``name`` and the triples among them."""
        self._require(name)
        check_direction(direction)
        if k < 0:
            raise StoreError(f"k must be >= 0, got {k}")
        instance = KTYPE_CLASSES[KnowledgeType.INSTANCE]

        def adjacent(node: str) -> Iterator[str]:
            for other in self._adjacent(node, direction):
                if instances or (entity_uri(other), RDF.type, instance) not in self.graph:
                    yield other

        hops = bfs_hops(name, k, adjacent)
        triples = {
            Triple(head, relation, tail)
            for head in hops
            for relation, tail in self.out_edges(head)
            if tail in hops
        }
        return Subgraph(center=name, hops=hops, triples=tuple(sorted(triples)))

    def shortest_path(self, source: str, target: str, directed: bool = False) -> list[str] | None:
        """Return the lexicographically smallest shortest path, or ``None`` (see the interface)."""
        for name in (source, target):
            self._require(name)
        if source == target:
            return [source]
        direction: Direction = "out" if directed else "both"
        parent: dict[str, str | None] = {source: None}
        queue = deque([source])
        while queue:
            node = queue.popleft()
            for neighbour in sorted(set(self._adjacent(node, direction))):
                if neighbour in parent:
                    continue
                parent[neighbour] = node
                if neighbour == target:
                    return unwind_path(parent, target)
                queue.append(neighbour)
        return None

    # ---------------------------------------------------------------- helpers
    def _require(self, name: str) -> URIRef:
        subject = entity_uri(name)
        if (subject, RDF.type, OWL.NamedIndividual) not in self.graph:
            raise UnknownEntityError(name)
        return subject

    def _names(self) -> Iterator[str]:
        for subject in self.graph.subjects(RDF.type, OWL.NamedIndividual):
            yield entity_name(subject)  # type: ignore[arg-type]

    def _triples(self, relation: str | None) -> Iterator[Triple]:
        predicates = [KGR[relation]] if relation is not None else list(_RELATION_OF)
        for predicate in predicates:
            for s, o in self.graph.subject_objects(predicate):
                yield Triple(entity_name(s), _RELATION_OF[predicate], entity_name(o))  # type: ignore[arg-type]

    def _adjacent(
        self, name: str, direction: Direction, relation: str | None = None
    ) -> Iterator[str]:
        node = entity_uri(name)
        predicates = [KGR[relation]] if relation is not None else None
        if direction in ("out", "both"):
            for p, o in self.graph.predicate_objects(node):
                if (predicates is None and p in _RELATION_OF) or (predicates and p in predicates):
                    yield entity_name(o)  # type: ignore[arg-type]
        if direction in ("in", "both"):
            for s, p in self.graph.subject_predicates(node):
                if (predicates is None and p in _RELATION_OF) or (predicates and p in predicates):
                    yield entity_name(s)  # type: ignore[arg-type]


def _literal(value: PropertyValue) -> Literal:
    if isinstance(value, list):
        return Literal(json.dumps(value), datatype=JSON_LIST)
    if isinstance(value, bool):
        return Literal(value, datatype=XSD.boolean)
    if isinstance(value, int):
        return Literal(value, datatype=XSD.integer)
    if isinstance(value, float):
        return Literal(repr(value), datatype=XSD.double)
    return Literal(value, datatype=XSD.string)


def _value(literal: Literal) -> PropertyValue:
    if literal.datatype == JSON_LIST:
        return json.loads(str(literal))
    if literal.datatype == XSD.double:
        return float(str(literal))
    if literal.datatype == XSD.string:
        return str(literal)
    value = literal.toPython()
    return str(value) if isinstance(value, Literal) else value

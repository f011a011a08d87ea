"""Write the make-drink knowledge into a knowledge base.

What goes where (paper, sections 3 and 6.2):

* **ontology**: affordances, categories, forms, packagings, materials, beverages (with their
  physical properties and ``category``/``form``/``packaging``/``material`` edges, less those
  its ``not_in_graph`` lists), objects,
  agents, scene (with ``on``/``in``), action concepts (roles, allowed complements and symbolic
  pre/postconditions as properties), skills (their step patterns as a property, ``subject`` and
  ``contain`` edges to the action concepts they use) and task types;
* **templates** of the priors: the task node ``instanceof`` its task type and ``instanceof``
  the skill it instantiates (this is the skill link; a composite task has none itself, its
  sub-tasks have it), ``object`` its beverage(s), ``contain`` each action and sub-task,
  ``start``/``end`` and a ``next`` chain; each hashed action ``instanceof`` its concept with
  ``subject``, ``object`` and one complement edge. Sub-tasks (``Make_Coffee_a__Pour_Coffee_a.t``)
  ``contain`` their share of the parent's actions, with their own ``start``/``end``;
* **tests**: by default only the task node (``instanceof`` task type, ``object`` beverage);
  ``include_tests="full"`` adds their ground-truth templates, ``"none"`` leaves them out.

Template and task-type nodes carry ``role`` (prior/test) and ``goal`` properties. The sequence
rules themselves are not written: they are what an agent must infer.

Example:
    >>> kb = build_make_drink_kb()
    >>> len(kb.action_sequence("Make_Coffee_a.t"))
    10
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping
from typing import Literal

from kg.errors import StoreError
from kg.makedrink.catalogue import load_catalogue
from kg.makedrink.model import GRAPH_ATTRIBUTES, Catalogue, Concept, StaticEntity, Template
from kg.makedrink.rules import Plan, goal, plan_template
from kg.schema import KnowledgeType, Layer
from kg.store.base import Entity, KnowledgeBase, PropertyValue, Triple

IncludeTests = Literal["task_nodes", "full", "none"]
INCLUDE_TESTS: tuple[str, ...] = ("task_nodes", "full", "none")

_ONTOLOGY = KnowledgeType.ONTOLOGY
_TEMPLATE = KnowledgeType.TEMPLATE


class _Graph:
    """Entities and triples collected in order, entities unique by name."""

    def __init__(self) -> None:
        self.entities: dict[str, Entity] = {}
        self.triples: list[Triple] = []

    def entity(
        self,
        name: str,
        layer: Layer,
        ktype: KnowledgeType,
        description: str = "",
        properties: Mapping[str, PropertyValue] | None = None,
    ) -> None:
        if name in self.entities:
            raise StoreError(f"make-drink graph: entity {name!r} would be written twice")
        props = {k: v for k, v in (properties or {}).items() if v != [] and v != ""}
        self.entities[name] = Entity(name, layer, ktype, description, props)

    def edge(self, head: str, relation: str, tail: str) -> None:
        self.triples.append(Triple(head, relation, tail))


def _concept(graph: _Graph, concept: Concept) -> None:
    props: dict[str, PropertyValue] = {"label": concept.label, **concept.properties}
    if concept.section == "forms":
        props["particle_radius"] = concept.particle_radius  # type: ignore[attr-defined]
        props["particles_per_dose"] = concept.particles_per_dose  # type: ignore[attr-defined]
    graph.entity(concept.name, Layer.OBJECT, _ONTOLOGY, concept.description, props)
    for affordance in concept.affords:
        graph.edge(concept.name, "affords", f"{affordance}.o")
    for relation, target in concept.relations:
        graph.edge(concept.name, relation, target)


def _static(graph: _Graph, entity: StaticEntity, layer: Layer) -> None:
    props = {"label": entity.label, **entity.properties}
    graph.entity(entity.name, layer, _ONTOLOGY, entity.description, props)
    for affordance in entity.affords:
        graph.edge(entity.name, "affords", f"{affordance}.o")
    for relation, target in entity.relations:
        graph.edge(entity.name, relation, target)


def _ontology(graph: _Graph, cat: Catalogue) -> None:
    for table in (cat.affordances, cat.categories, cat.forms, cat.packagings, cat.materials):
        for concept in table.values():
            _concept(graph, concept)
    for table, layer in (
        (cat.objects, Layer.OBJECT),
        (cat.agents, Layer.AGENT),
        (cat.scene, Layer.SCENE),
    ):
        for entity in table.values():
            _static(graph, entity, layer)
    for bev in cat.beverages.values():
        props: dict[str, PropertyValue] = {
            "label": bev.label,
            "size": list(bev.size),  # m
            "mass": bev.mass,  # kg
            "shape": bev.shape,
            "colour": list(bev.colour),  # RGBA
            **bev.properties,
        }
        graph.entity(bev.name, Layer.OBJECT, _ONTOLOGY, bev.description or bev.label, props)
        for relation in GRAPH_ATTRIBUTES:
            if relation not in bev.not_in_graph:
                graph.edge(bev.name, relation, f"{getattr(bev, relation)}.o")
    for action in cat.actions.values():
        props = {
            "subject_role": action.subject_role,
            "object_role": action.object_role,
            "complements": list(action.complements),
            "pre": [str(x) for x in action.pre],
            "post": [str(x) for x in action.post],
        }
        for relation, (pre, post) in action.by_complement.items():
            props[f"pre_{relation}"] = [str(x) for x in pre]
            props[f"post_{relation}"] = [str(x) for x in post]
        graph.entity(action.name, Layer.ACTION, _ONTOLOGY, action.description, props)
    for skill in cat.skills.values():
        steps = [
            f"{s.action}({s.subject}, {s.object}, {s.relation} {s.target})" for s in skill.steps
        ]
        graph.entity(skill.name, Layer.SKILL, _ONTOLOGY, skill.description, {"steps": steps})
        graph.edge(skill.name, "subject", skill.subject)
        for concept in dict.fromkeys(f"{s.action}.a" for s in skill.steps):
            graph.edge(skill.name, "contain", concept)
    for task in cat.task_types.values():
        props = {"verb": task.verb, "goal": list(task.goal)}
        graph.entity(task.name, Layer.TASK, _ONTOLOGY, task.description, props)


def _description(cat: Catalogue, tpl: Template) -> str:
    if tpl.description:
        return tpl.description
    labels = ", ".join(f"{cat.beverages[b].label} ({b})" for b in tpl.beverages)
    return f"{cat.task_types[tpl.task_type].description} Beverage: {labels}."


def _task_node(graph: _Graph, cat: Catalogue, tpl: Template) -> None:
    props = {"role": tpl.role, "goal": goal(cat, tpl)}
    graph.entity(tpl.name, Layer.TASK, _TEMPLATE, _description(cat, tpl), props)
    graph.edge(tpl.name, "instanceof", cat.task_types[tpl.task_type].name)
    for bev in tpl.beverages:
        graph.edge(tpl.name, "object", f"{bev}.o")


def _sequence(graph: _Graph, plan: Plan, objects: Iterable[str], top: bool) -> None:
    """Write a plan's sequence links (and, at the top, its action entities)."""
    if not top:
        graph.entity(plan.name, Layer.TASK, _TEMPLATE, f"Sub-task of {plan.name.split('__')[0]}.")
        for obj in objects:
            graph.edge(plan.name, "object", obj)
    if plan.skill:
        graph.edge(plan.name, "instanceof", plan.skill)
    for step in plan.steps:
        if top:
            graph.entity(step.name, Layer.ACTION, _TEMPLATE)
            graph.edge(step.name, "instanceof", step.concept)
            if step.subject:
                graph.edge(step.name, "subject", step.subject)
            if step.object:
                graph.edge(step.name, "object", step.object)
            for relation, target in step.complements:
                graph.edge(step.name, relation, target)
        graph.edge(plan.name, "contain", step.name)
    graph.edge(plan.name, "start", plan.steps[0].name)
    graph.edge(plan.name, "end", plan.steps[-1].name)
    if top:
        for a, b in itertools.pairwise(plan.steps):
            graph.edge(a.name, "next", b.name)
    for part in plan.parts:
        graph.edge(plan.name, "contain", part.name)
        _sequence(graph, part, objects, top=False)


def make_drink_graph(
    catalogue: Catalogue | None = None, include_tests: IncludeTests = "task_nodes"
) -> tuple[list[Entity], list[Triple]]:
    """Return the entities and triples of the make-drink knowledge, in a deterministic order.

    Args:
        catalogue: The knowledge; the packaged catalogue when omitted.
        include_tests: ``task_nodes`` (test task nodes only), ``full`` (with their ground-truth
            templates) or ``none``.

    Raises:
        ValueError: For an unknown ``include_tests``.
        StoreError: If two template actions would share a hashed name.
    """
    if include_tests not in INCLUDE_TESTS:
        raise ValueError(
            f"include_tests={include_tests!r}; use one of {', '.join(map(repr, INCLUDE_TESTS))}"
        )
    cat = catalogue if catalogue is not None else load_catalogue()
    graph = _Graph()
    _ontology(graph, cat)
    for tpl in cat.templates.values():
        if tpl.role == "test" and include_tests == "none":
            continue
        _task_node(graph, cat, tpl)
        if tpl.role == "prior" or include_tests == "full":
            plan = plan_template(cat, tpl)
            _sequence(graph, plan, [f"{b}.o" for b in tpl.beverages], top=True)
    return list(graph.entities.values()), list(dict.fromkeys(graph.triples))


def build_make_drink_kb(
    catalogue: Catalogue | None = None,
    kb: KnowledgeBase | None = None,
    include_tests: IncludeTests = "task_nodes",
    fuse_skillkg: KnowledgeBase | None = None,
) -> KnowledgeBase:
    """Build the make-drink knowledge base (or add the knowledge to an existing one).

    Args:
        catalogue: The knowledge; the packaged catalogue when omitted.
        kb: The store to write into; a new :class:`~kg.store.MemoryStore` when omitted.
        include_tests: See :func:`make_drink_graph`.
        fuse_skillkg: A store already holding SkillKG (or any knowledge): our knowledge is
            added into it, entities of the same name merge (their existing description is
            kept, our properties are added). Give ``kb`` or ``fuse_skillkg``, not both.

    Returns:
        The store written to.

    Raises:
        ValueError: If both ``kb`` and ``fuse_skillkg`` are given.
        StoreError: If a shared name has another layer or knowledge type in the target; the
            write is all-or-nothing, so the target is unchanged then.
    """
    if kb is not None and fuse_skillkg is not None and kb is not fuse_skillkg:
        raise ValueError("give either kb or fuse_skillkg (the store to add into), not both")
    target = fuse_skillkg if fuse_skillkg is not None else kb
    if target is None:
        from kg.store.memory import MemoryStore

        target = MemoryStore()
    entities, triples = make_drink_graph(catalogue, include_tests)
    written = []
    for entity in entities:
        if target.has_entity(entity.name):
            present = target.get_entity(entity.name)
            if (present.layer, present.ktype) != (entity.layer, entity.ktype):
                raise StoreError(
                    f"cannot fuse: {entity.name!r} is {present.layer.value}/"
                    f"{present.ktype.value} in the target store but "
                    f"{entity.layer.value}/{entity.ktype.value} in the make-drink knowledge; "
                    "rename it in the catalogue"
                )
            entity = Entity(entity.name, entity.layer, entity.ktype, "", entity.properties)
        written.append(entity)
    target.add(written, triples)
    return target

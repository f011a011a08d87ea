"""The make-drink catalogue as typed, immutable dataclasses (parsed by :mod:`catalogue`).

Section keys are bare names; :attr:`name` properties give the knowledge-graph entity names
(``coffee_a`` -> ``coffee_a.o``). See ``data/make_drink.toml`` for the meaning of each field.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from kg.makedrink.containers import Container
from kg.makedrink.predicates import Literal
from kg.store.base import PropertyValue

#: Fields of a beverage a rule's ``when`` may test.
CONDITION_FIELDS: tuple[str, ...] = ("beverage", "category", "form", "packaging", "material")
ROLES: tuple[str, ...] = ("prior", "test")
#: A beverage's attributes that the knowledge graph holds as edges (``coffee_a.o form granules.o``).
GRAPH_ATTRIBUTES: tuple[str, ...] = ("category", "form", "packaging", "material")


@dataclass(frozen=True)
class Concept:
    """A property-value concept: an affordance, category, form, packaging or material.

    Attributes:
        key: The bare key, e.g. ``jar``.
        section: The TOML section, e.g. ``packagings``.
        label: Human text.
        description: Longer text.
        affords: Affordance keys (packagings).
        relations: ``(relation, target entity)`` edges, in file order.
        properties: Further properties.
    """

    key: str
    section: str
    label: str
    description: str = ""
    affords: tuple[str, ...] = ()
    relations: tuple[tuple[str, str], ...] = ()
    properties: Mapping[str, PropertyValue] = field(default_factory=dict)

    @property
    def name(self) -> str:
        """The entity name, e.g. ``jar.o``."""
        return f"{self.key}.o"


@dataclass(frozen=True)
class Form(Concept):
    """A beverage form, with what the simulator needs to make its particles.

    Attributes:
        particle_radius: Radius of one simulated particle, m.
        particles_per_dose: Particles in one serving.
        phase: How the simulation moves its particles: ``liquid`` or ``powder``.
        carbonated: Whether it is a carbonated drink (see :mod:`kg.makedrink.containers`).
    """

    particle_radius: float = 0.0
    particles_per_dose: int = 0
    phase: str = "powder"
    carbonated: bool = False


@dataclass(frozen=True)
class Packaging(Concept):
    """A packaging, with the container model the simulation builds its packages from.

    Attributes:
        container: The model (:mod:`kg.makedrink.containers`), ``None`` when the file gives
            none and the packaging is not one of the packaged catalogue's.
    """

    container: Container | None = None


@dataclass(frozen=True)
class StaticEntity:
    """An object, agent or scene entity.

    Attributes:
        name: The entity name with suffix, e.g. ``cup.o``.
        section: ``objects``, ``agents`` or ``scene``.
        label: Human text.
        description: Longer text.
        affords: Affordance keys.
        relations: ``(relation, target entity)`` edges, in file order.
        properties: Physical and other properties.
    """

    name: str
    section: str
    label: str
    description: str = ""
    affords: tuple[str, ...] = ()
    relations: tuple[tuple[str, str], ...] = ()
    properties: Mapping[str, PropertyValue] = field(default_factory=dict)


@dataclass(frozen=True)
class Beverage:
    """One beverage product (``key`` e.g. ``coffee_a``, ``label`` human text).

    ``category``, ``form``, ``packaging`` and ``material`` are keys of those sections; ``size``
    is the package's (x, y, z) in m, ``mass`` in kg, ``shape`` ``cylinder`` or ``box`` and
    ``colour`` RGBA in [0, 1]. ``not_in_graph`` lists the attribute edges (of
    :data:`GRAPH_ATTRIBUTES`) the knowledge graph leaves out: the rules, the ground truth and
    the simulation still use every attribute.
    """

    key: str
    label: str
    category: str
    form: str
    packaging: str
    material: str
    size: tuple[float, float, float]
    mass: float
    shape: str
    colour: tuple[float, float, float, float]
    description: str = ""
    properties: Mapping[str, PropertyValue] = field(default_factory=dict)
    not_in_graph: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        """The entity name, e.g. ``coffee_a.o``."""
        return f"{self.key}.o"

    def field_value(self, name: str) -> str:
        """The value a rule condition tests (``beverage`` is the key itself)."""
        return self.key if name == "beverage" else str(getattr(self, name))


@dataclass(frozen=True)
class ActionSpec:
    """An action primitive with its roles and symbolic conditions.

    Attributes:
        key: E.g. ``pour``.
        description: What the action does.
        subject_role, object_role: What the subject and object are.
        complements: Allowed complement relations.
        pre, post: Conditions for every complement.
        by_complement: Extra ``(pre, post)`` per complement relation.
    """

    key: str
    description: str
    subject_role: str
    object_role: str
    complements: tuple[str, ...]
    pre: tuple[Literal, ...] = ()
    post: tuple[Literal, ...] = ()
    by_complement: Mapping[str, tuple[tuple[Literal, ...], tuple[Literal, ...]]] = field(
        default_factory=dict
    )

    @property
    def name(self) -> str:
        """The concept name, e.g. ``pour.a``."""
        return f"{self.key}.a"

    def conditions(self, relation: str) -> tuple[tuple[Literal, ...], tuple[Literal, ...]]:
        """The pre- and postconditions of the action with complement ``relation``."""
        extra_pre, extra_post = self.by_complement.get(relation, ((), ()))
        return self.pre + extra_pre, self.post + extra_post


@dataclass(frozen=True)
class StepPattern:
    """One step of a skill or explicit template sequence, placeholders left for beverages.

    Attributes:
        action: The action key, e.g. ``pick``.
        subject: The performer (entity name).
        object: Entity name or ``{beverage}``-style placeholder.
        relation: The complement relation, e.g. ``from``.
        target: Entity name or placeholder.
    """

    action: str
    subject: str
    object: str
    relation: str
    target: str


@dataclass(frozen=True)
class Skill:
    """A skill (``key`` e.g. ``Scoop_Into_Cup``): an action-sequence pattern of ``subject``."""

    key: str
    description: str
    subject: str
    steps: tuple[StepPattern, ...]

    @property
    def name(self) -> str:
        """The entity name, e.g. ``Scoop_Into_Cup.s``."""
        return f"{self.key}.s"


@dataclass(frozen=True)
class Condition:
    """A rule's ``when``: field to allowed values; every field must match."""

    allowed: Mapping[str, frozenset[str]] = field(default_factory=dict)

    def matches(self, beverage: Beverage) -> bool:
        """Whether the beverage satisfies every field (an empty condition always does)."""
        return all(beverage.field_value(f) in values for f, values in self.allowed.items())

    def describe(self) -> str:
        """E.g. ``packaging in {jar, tin}``, or ``always``."""
        if not self.allowed:
            return "always"
        return " and ".join(f"{f} in {{{', '.join(sorted(v))}}}" for f, v in self.allowed.items())


@dataclass(frozen=True)
class Part:
    """One sub-task of a rule or of a task type's preparation.

    Attributes:
        kind: ``task`` (another task type's rule) or ``skill``.
        ref: The task type or skill key.
        verb: The first word(s) of the sub-task name (``Pour``, ``Pour_Water``).
        when: Only for beverages matching it.
    """

    kind: str
    ref: str
    verb: str
    when: Condition = field(default_factory=Condition)


@dataclass(frozen=True)
class Rule:
    """A sequence rule: when a beverage matches, the task instantiates a skill or parts.

    Attributes:
        task_type: The task type key.
        index: Position among the task type's rules (0-based; first match wins).
        when: The condition.
        skill: The skill key (a single-skill rule), or ``None``.
        parts: The sub-tasks (a composite rule), or empty.
    """

    task_type: str
    index: int
    when: Condition
    skill: str | None = None
    parts: tuple[Part, ...] = ()

    @property
    def entry(self) -> str:
        """The TOML entry, e.g. ``rules.Pour_Drink[0]``."""
        return f"rules.{self.task_type}[{self.index}]"


@dataclass(frozen=True)
class TaskType:
    """A task type of the task ontology (``key`` e.g. ``Pour_Drink``).

    ``verb`` is the first word of its templates' names, ``goal`` its goal literal patterns
    (``{beverage}`` left in) and ``prepare`` the parts run before such a task starts.
    """

    key: str
    description: str
    verb: str
    goal: tuple[str, ...]
    prepare: tuple[Part, ...] = ()

    @property
    def name(self) -> str:
        """The entity name, e.g. ``Pour_Drink.t``."""
        return f"{self.key}.t"


@dataclass(frozen=True)
class Template:
    """A task template of the benchmark.

    Attributes:
        key: E.g. ``Pour_Coffee_a``.
        task_type: The task type key.
        beverages: Beverage keys, in order.
        role: ``prior`` (stored with its sequence) or ``test``.
        description: Text (generated when omitted).
        steps: An explicit sequence overriding the rules, or ``None``.
    """

    key: str
    task_type: str
    beverages: tuple[str, ...]
    role: str
    description: str = ""
    steps: tuple[StepPattern, ...] | None = None

    @property
    def name(self) -> str:
        """The entity name, e.g. ``Pour_Coffee_a.t``."""
        return f"{self.key}.t"


@dataclass(frozen=True)
class Catalogue:
    """The whole make-drink knowledge, validated.

    Attributes:
        path: The file it was read from.
        meta: The ``[meta]`` table.
        placeholders: Placeholder name to entity name.
        initial_facts: Initial-state fact patterns.
        affordances, categories, forms, packagings, materials: Concepts by key.
        objects, agents, scene: Static entities by entity name.
        beverages, actions, skills, task_types, templates: By key.
        rules: Each task type's rules, in evaluation order.
    """

    path: Path
    meta: Mapping[str, PropertyValue]
    placeholders: Mapping[str, str]
    initial_facts: tuple[str, ...]
    affordances: Mapping[str, Concept]
    categories: Mapping[str, Concept]
    forms: Mapping[str, Form]
    packagings: Mapping[str, Packaging]
    materials: Mapping[str, Concept]
    objects: Mapping[str, StaticEntity]
    agents: Mapping[str, StaticEntity]
    scene: Mapping[str, StaticEntity]
    beverages: Mapping[str, Beverage]
    actions: Mapping[str, ActionSpec]
    skills: Mapping[str, Skill]
    task_types: Mapping[str, TaskType]
    rules: Mapping[str, tuple[Rule, ...]]
    templates: Mapping[str, Template]

    def template(self, name: str) -> Template:
        """Return a template by key or entity name (``Pour_Coffee_a`` or ``Pour_Coffee_a.t``).

        Raises:
            KeyError: If there is none; the message lists the known ones.
        """
        key = name[:-2] if name.endswith(".t") else name
        try:
            return self.templates[key]
        except KeyError:
            raise KeyError(
                f"unknown template {name!r} in {self.path}; known: {', '.join(self.templates)}"
            ) from None

    def beverage(self, name: str) -> Beverage:
        """Return a beverage by key or entity name (``coffee_a`` or ``coffee_a.o``).

        Raises:
            KeyError: If there is none.
        """
        key = name[:-2] if name.endswith(".o") else name
        try:
            return self.beverages[key]
        except KeyError:
            raise KeyError(
                f"unknown beverage {name!r} in {self.path}; known: {', '.join(self.beverages)}"
            ) from None

    def priors(self, task_type: str | None = None) -> list[Template]:
        """The prior templates (of one task type, if given), in file order."""
        return self._by_role("prior", task_type)

    def tests(self, task_type: str | None = None) -> list[Template]:
        """The test templates (of one task type, if given), in file order."""
        return self._by_role("test", task_type)

    def _by_role(self, role: str, task_type: str | None) -> list[Template]:
        return [
            t
            for t in self.templates.values()
            if t.role == role and (task_type is None or t.task_type == task_type)
        ]

    def affordances_of(self, entity: str) -> frozenset[str]:
        """What an entity affords: its own ``affords`` and, for a beverage, its packaging's."""
        for table in (self.objects, self.agents, self.scene):
            if entity in table:
                return frozenset(table[entity].affords)
        key = entity[:-2] if entity.endswith(".o") else entity
        if key in self.beverages:
            return frozenset(self.packagings[self.beverages[key].packaging].affords)
        return frozenset()

    def affordance_table(self) -> dict[str, frozenset[str]]:
        """Every entity with affordances, to its affordances."""
        names = [*self.objects, *self.agents, *self.scene]
        names += [b.name for b in self.beverages.values()]
        table = {name: self.affordances_of(name) for name in names}
        return {name: value for name, value in table.items() if value}

    def summary(self) -> dict[str, int]:
        """Counts of beverages, categories, ..., templates, priors and tests."""
        return {
            "beverages": len(self.beverages),
            "categories": len(self.categories),
            "forms": len(self.forms),
            "packagings": len(self.packagings),
            "actions": len(self.actions),
            "skills": len(self.skills),
            "task_types": len(self.task_types),
            "templates": len(self.templates),
            "priors": len(self.priors()),
            "tests": len(self.tests()),
        }

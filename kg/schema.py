"""The hierarchical knowledge schema: layers, knowledge types, name suffixes and relations.

The paper organises manipulation knowledge along two dimensions (section 3):

* six **layers** of factors, three static (object, agent, scene) and three dynamic
  (task, skill, action);
* three **knowledge types**: ontology (concepts), template (a task or skill as an action
  sequence) and instance (one logged execution of a template).

Entity names carry a suffix naming their layer (``.o`` object, ``.i`` agent, ``.l`` scene,
``.t`` task, ``.s`` skill, ``.a`` action). Template actions carry a random hash suffix before
the layer suffix (``place_UWBL3G.a``), linked to their concept (``place.a``) by ``instanceof``.

Example:
    >>> parse_name("place_UWBL3G.a")
    ParsedName(name='place_UWBL3G.a', stem='place', layer=<Layer.ACTION: 'action'>, \
identifier='UWBL3G')
    >>> parse_name("place_UWBL3G.a").concept
    'place.a'
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from enum import StrEnum

from kg.errors import SchemaError


class Layer(StrEnum):
    """The six layers of manipulation factors (paper, section 3.1)."""

    OBJECT = "object"
    AGENT = "agent"
    SCENE = "scene"
    TASK = "task"
    SKILL = "skill"
    ACTION = "action"

    @property
    def is_static(self) -> bool:
        """Whether the layer describes a static factor (object, agent, scene)."""
        return self in (Layer.OBJECT, Layer.AGENT, Layer.SCENE)


class KnowledgeType(StrEnum):
    """The three knowledge types (paper, section 3.2)."""

    ONTOLOGY = "ontology"
    TEMPLATE = "template"
    INSTANCE = "instance"


#: Name suffix (without the dot) of each layer. ``.i`` is the paper's suffix for the subject
#: of an action (an agent); ``.s`` is ours for skills, which SkillKG does not name.
SUFFIX_TO_LAYER: dict[str, Layer] = {
    "o": Layer.OBJECT,
    "i": Layer.AGENT,
    "l": Layer.SCENE,
    "t": Layer.TASK,
    "s": Layer.SKILL,
    "a": Layer.ACTION,
}
LAYER_TO_SUFFIX: dict[Layer, str] = {layer: suffix for suffix, layer in SUFFIX_TO_LAYER.items()}

#: The 18 relations of SkillKG-meta, in the order of its ``relations.txt``.
SKILLKG_RELATIONS: tuple[str, ...] = (
    "instanceof",
    "subject",
    "object",
    "from",
    "into",
    "next",
    "contain",
    "start",
    "end",
    "on",
    "with",
    "in",
    "beside",
    "under",
    "to",
    "typeof",
    "hypernym",
    "ingredient",
)

#: The published embedding split names the template-to-concept relation ``category``.
SPLIT_ONLY_RELATIONS: tuple[str, ...] = ("category",)

#: Property relations of our make-drink knowledge (object to property-value concept).
PROPERTY_RELATIONS: tuple[str, ...] = ("form", "packaging", "material", "affords")

#: Relations of the instance layer: an instance to the template it executes (``instanceof``
#: is reused), and an instance action to the template action it maps.
INSTANCE_RELATIONS: tuple[str, ...] = ("executes",)

#: Every relation the schema knows, in a stable order (used for relation ids).
RELATIONS: tuple[str, ...] = (
    SKILLKG_RELATIONS + SPLIT_ONLY_RELATIONS + PROPERTY_RELATIONS + INSTANCE_RELATIONS
)
RELATION_IDS: dict[str, int] = {name: index for index, name in enumerate(RELATIONS)}

#: Relations that name where or with what an action happens (the "object complement").
COMPLEMENT_RELATIONS: tuple[str, ...] = (
    "from",
    "into",
    "on",
    "with",
    "in",
    "beside",
    "under",
    "to",
)

_HASH_PATTERN = re.compile(r"^(?P<stem>.+)_(?P<id>[A-Za-z0-9]{6})$")

#: The longest entity name, in characters, that every backend stores and indexes. Neo4j keys
#: its ``(namespace, name)`` index entries in about 8 KB (a longer name is refused there);
#: 256 characters of up to 4 UTF-8 bytes each stay well inside that, and are over five times
#: the longest name of SkillKG (45 characters).
MAX_NAME_LENGTH = 256


@dataclass(frozen=True)
class ParsedName:
    """An entity name split into its parts.

    Attributes:
        name: The full name, e.g. ``place_UWBL3G.a``.
        stem: The name without identifier and suffix, e.g. ``place``.
        layer: The layer the suffix names.
        identifier: The 6-character hash of a template action, or ``None``.
    """

    name: str
    stem: str
    layer: Layer
    identifier: str | None

    @property
    def suffix(self) -> str:
        """The layer suffix without the dot, e.g. ``a``."""
        return LAYER_TO_SUFFIX[self.layer]

    @property
    def concept(self) -> str:
        """The ontology concept this name instantiates (``place.a`` for ``place_UWBL3G.a``)."""
        return f"{self.stem}.{self.suffix}"


def layer_of(name: str) -> Layer:
    """Return the layer named by an entity's suffix.

    Args:
        name: An entity name such as ``cup.o``.

    Returns:
        The layer of the entity.

    Raises:
        SchemaError: If the name has no suffix or an unknown one, or is longer than
            :data:`MAX_NAME_LENGTH`.
    """
    if not isinstance(name, str):
        raise SchemaError(f"an entity name must be a string, got {type(name).__name__}")
    if len(name) > MAX_NAME_LENGTH:
        raise SchemaError(
            f"entity name {name[:40]!r}... has {len(name)} characters; names are limited to "
            f"{MAX_NAME_LENGTH} (kg.schema.MAX_NAME_LENGTH) so that every backend can index them"
        )
    stem, dot, suffix = name.rpartition(".")
    if not dot or not stem:
        raise SchemaError(
            f"entity name {name!r} has no layer suffix; expected one of "
            f"{', '.join('.' + s for s in SUFFIX_TO_LAYER)}"
        )
    try:
        return SUFFIX_TO_LAYER[suffix]
    except KeyError:
        raise SchemaError(
            f"entity name {name!r} has unknown suffix '.{suffix}'; expected one of "
            f"{', '.join('.' + s for s in SUFFIX_TO_LAYER)}"
        ) from None


def parse_name(name: str) -> ParsedName:
    """Split an entity name into stem, layer and (for template actions) identifier.

    Only action names carry identifiers: ``place_UWBL3G.a`` has stem ``place`` and identifier
    ``UWBL3G``; ``Pour_Coffee_a.t`` is a task named ``Pour_Coffee_a`` with no identifier.

    Args:
        name: An entity name.

    Returns:
        The parsed name.

    Raises:
        SchemaError: If the suffix is missing or unknown.
    """
    layer = layer_of(name)
    stem = name.rpartition(".")[0]
    identifier = None
    if layer is Layer.ACTION:
        match = _HASH_PATTERN.match(stem)
        if match:
            stem, identifier = match.group("stem"), match.group("id")
    return ParsedName(name=name, stem=stem, layer=layer, identifier=identifier)


def template_action_name(concept: str, identifier: str) -> str:
    """Build a template action name from its concept and hash identifier.

    Args:
        concept: An action concept such as ``pour.a``.
        identifier: A 6-character alphanumeric identifier.

    Returns:
        The template action name, e.g. ``pour_X1Y2Z3.a``.

    Raises:
        SchemaError: If the concept is not an action concept or the identifier is malformed.
    """
    parsed = parse_name(concept)
    if parsed.layer is not Layer.ACTION or parsed.identifier is not None:
        raise SchemaError(f"{concept!r} is not an action concept such as 'pour.a'")
    if not re.fullmatch(r"[A-Za-z0-9]{6}", identifier):
        raise SchemaError(f"identifier {identifier!r} must be 6 letters or digits")
    return f"{parsed.stem}_{identifier}.a"


def check_relation(relation: str) -> str:
    """Return ``relation`` if the schema knows it.

    Args:
        relation: A relation name.

    Returns:
        The same name.

    Raises:
        SchemaError: If the relation is unknown; the message lists the known ones.
    """
    if relation not in RELATION_IDS:
        raise SchemaError(f"unknown relation {relation!r}; known relations: {', '.join(RELATIONS)}")
    return relation


def default_knowledge_type(name: str) -> KnowledgeType:
    """Infer the knowledge type of an entity from its name, as for SkillKG's entities.

    Hashed actions (``take_0fof1g.a``) and tasks (which in SkillKG own an action sequence) are
    templates; everything else (action concepts, objects, agents, scenes, skills) is ontology.
    Instances are never inferred: they are created by logging an execution.

    Args:
        name: An entity name.

    Returns:
        The inferred knowledge type.
    """
    parsed = parse_name(name)
    if parsed.layer is Layer.TASK or parsed.identifier is not None:
        return KnowledgeType.TEMPLATE
    return KnowledgeType.ONTOLOGY

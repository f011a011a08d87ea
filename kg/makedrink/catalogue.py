"""Load and validate the make-drink catalogue (``data/make_drink.toml``, or a user's copy).

The file format is documented in the header of the packaged TOML. Every problem is reported as
a :class:`~kg.errors.DataFormatError` naming the file, the line where it can be found, the
entry (``beverages.coffee_a``) and the field. This module reads the static layers (concepts,
objects, agents, scene, beverages); :mod:`kg.makedrink.dynamic` reads actions, skills, task
types, rules and templates; :mod:`kg.makedrink.rules` finally checks every template's sequence.

Example:
    >>> catalogue = load_catalogue()
    >>> catalogue.summary()["templates"], len(catalogue.priors()), len(catalogue.tests())
    (36, 9, 27)
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from kg.errors import DataFormatError, DataNotFoundError
from kg.makedrink import dynamic, rules
from kg.makedrink.containers import check_package, form_phase, packaging_container
from kg.makedrink.fields import Entry, Source, check_key, entries
from kg.makedrink.model import (
    GRAPH_ATTRIBUTES,
    Beverage,
    Catalogue,
    Concept,
    Form,
    Packaging,
    StaticEntity,
)
from kg.makedrink.placeholders import fill, is_beverage_placeholder, placeholders_in
from kg.makedrink.predicates import Literal, PredicateError, parse_literal
from kg.makedrink.rule_checks import check_rules
from kg.schema import RELATIONS

#: Top-level sections and the suffix of the entities each defines (``None``: no entities).
SECTIONS: dict[str, str | None] = {
    "meta": None,
    "placeholders": None,
    "initial_state": None,
    "affordances": "o",
    "categories": "o",
    "forms": "o",
    "packagings": "o",
    "materials": "o",
    "objects": "o",
    "beverages": "o",
    "agents": "i",
    "scene": "l",
    "actions": "a",
    "skills": "s",
    "task_types": "t",
    "rules": None,
    "templates": "t",
}
REQUIRED: tuple[str, ...] = ("beverages", "actions", "skills", "task_types", "templates")
SHAPES: tuple[str, ...] = ("cylinder", "box")
_CONCEPT_FIELDS = ("label", "description", "relations", "properties")
_STATIC_FIELDS = ("label", "description", "affords", "relations", "properties")
_BEVERAGE_FIELDS = (
    "label",
    "description",
    "category",
    "form",
    "packaging",
    "material",
    "size",
    "mass",
    "shape",
    "colour",
    "properties",
    "not_in_graph",
)


def default_path() -> Path:
    """The packaged catalogue, ``kg/makedrink/data/make_drink.toml``."""
    return Path(str(resources.files("kg.makedrink").joinpath("data/make_drink.toml")))


def load_catalogue(path: str | Path | None = None, check_execution: bool = True) -> Catalogue:
    """Read and validate a make-drink catalogue.

    Args:
        path: A TOML file; the packaged one when omitted.
        check_execution: Also run every template's sequence through the symbolic evaluator
            from its task's initial state and check that it reaches the goal.

    Returns:
        The validated catalogue.

    Raises:
        DataNotFoundError: If the file does not exist or is a directory.
        DataFormatError: If it is malformed (not UTF-8, TOML syntax, a missing or mistyped field, an
            unknown reference, a duplicate name, a template no rule covers, ...).
    """
    path = Path(path) if path is not None else default_path()
    return parse_catalogue(read_text(path), path, check_execution)


def read_text(path: Path, what: str = "make-drink catalogue", example: Path | None = None) -> str:
    """The text of the TOML file ``path`` (a catalogue, or ``what`` else).

    Args:
        path: The file.
        what: What it is, for messages.
        example: The packaged file of that kind, named in messages (the catalogue's default).

    Raises:
        DataNotFoundError: If ``path`` does not exist or is a directory (the message lists
            the directory's TOML files).
        DataFormatError: If the file is not UTF-8 text (naming the line and byte).
    """
    hint = f"pass the path of a TOML file such as the packaged {example or default_path()}"
    if path.is_dir():
        found = sorted(p.name for p in path.glob("*.toml"))
        inside = f" (it holds {', '.join(found)})" if found else " (it holds no .toml file)"
        raise DataNotFoundError(f"{what} {path} is a directory, not a file{inside}; {hint}")
    if not path.is_file():
        raise DataNotFoundError(f"{what} {path} does not exist; {hint}")
    data = path.read_bytes()
    try:
        return data.decode("utf-8-sig")  # a byte-order mark is tolerated
    except UnicodeDecodeError as error:
        line = data[: error.start].count(b"\n") + 1
        raise DataFormatError(
            path,
            f"not UTF-8 text: byte 0x{data[error.start]:02x} at offset {error.start} cannot be "
            f"decoded; save the {what} as UTF-8",
            line=line,
        ) from None


def parse_catalogue(text: str, path: str | Path, check_execution: bool = True) -> Catalogue:
    """Validate catalogue ``text`` read from ``path`` (see :func:`load_catalogue`)."""
    source = Source(path, text)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        match = re.search(r"line (\d+)", str(error))
        line = int(match.group(1)) if match else None
        raise DataFormatError(path, f"TOML syntax error: {error}", line=line) from None
    for section in data:
        if section not in SECTIONS:
            raise source.error(section, f"unknown section; known: {', '.join(SECTIONS)}")
    for section in REQUIRED:
        if not data.get(section):
            raise DataFormatError(path, f"missing or empty section [{section}]")
    context = Context(source, data)
    catalogue = Catalogue(path=source.path, **_static_layers(context), **dynamic.parse(context))
    try:
        check_rules(catalogue)
        rules.check_catalogue(catalogue, check_execution=check_execution)
    except rules.RuleError as error:
        raise source.error(error.entry, error.message, error.field) from None
    return catalogue


class Context:
    """What the parser knows while it reads: entity names, placeholders, parsed sections.

    Args:
        source: The file.
        data: Its parsed TOML.
    """

    def __init__(self, source: Source, data: Mapping[str, Any]) -> None:
        self.source, self.data = source, data
        self.owner: dict[str, str] = {}  # entity name -> entry that defines it
        self.values: dict[str, str] = {}  # global placeholders
        self.sections: dict[str, Mapping[str, Any]] = {}  # parsed sections by name
        for section, suffix in SECTIONS.items():
            table = data.get(section, {})
            if not isinstance(table, dict):
                raise source.error(section, f"expected a table of entries, got {table!r}")
            for key in table if suffix else ():
                entry = f"{section}.{key}"
                check_key(source, entry, key)
                name = f"{key}.{suffix}"
                if name in self.owner:
                    raise source.error(
                        entry,
                        f"duplicate entity name {name!r}, already defined by {self.owner[name]}",
                    )
                self.owner[name] = entry

    def entries(self, section: str) -> list[Entry]:
        """The entries of a section."""
        return entries(self.source, section, self.data)

    def known_entity(self, e: Entry, field: str, name: str) -> None:
        """Fail unless ``name`` is an entity the file defines."""
        if name not in self.owner:
            e.fail(
                field,
                f"unknown entity {name!r}; use a full name with suffix, such as 'cup.o', of an "
                "entity the file defines",
            )

    def fill(self, e: Entry, field: str, text: str) -> str:
        """Replace the global placeholders of ``text``; beverage placeholders stay."""
        for name in placeholders_in(text):
            if name not in self.values and not is_beverage_placeholder(name):
                known = ", ".join(["beverage", *self.values])
                e.fail(field, f"unknown placeholder {{{name}}} in {text!r}; known: {known}")
        return fill(text, self.values, keep_unknown=True)

    def literals(
        self, e: Entry, field: str, effect: bool, beverage_ok: bool = False
    ) -> tuple[tuple[Literal, ...], tuple[str, ...]]:
        """Parse a list of literals.

        Returns:
            The literals (beverage placeholders checked with a stand-in name) and the texts
            with the global placeholders filled.
        """
        literals, texts = [], []
        for text in e.texts(field, ()):
            filled = self.fill(e, field, text)
            left = placeholders_in(filled)
            if left and not beverage_ok:
                e.fail(field, f"{text!r}: beverage placeholders are not allowed here")
            try:
                literals.append(
                    parse_literal(fill(filled, dict.fromkeys(left, "x.o")), effect=effect)
                )
            except PredicateError as error:
                e.fail(field, str(error))
            texts.append(filled)
        return tuple(literals), tuple(texts)

    def relations(self, e: Entry) -> tuple[tuple[str, str], ...]:
        """The ``relations`` table: relation -> list of entity names."""
        found = []
        for relation, targets in e.subtable("relations", {}).items():
            if relation not in RELATIONS:
                known = ", ".join(RELATIONS)
                e.fail("relations", f"unknown relation {relation!r}; known: {known}")
            sub = Entry(e.source, e.entry, {f"relations.{relation}": targets})
            for target in sub.texts(f"relations.{relation}"):
                self.known_entity(e, f"relations.{relation}", target)
                found.append((relation, target))
        return tuple(found)


def _key(e: Entry) -> str:
    return e.entry.split(".", 1)[1]


def _static_layers(ctx: Context) -> dict[str, Any]:
    affordances = {}
    for key, text in ctx.data.get("affordances", {}).items():
        if not isinstance(text, str):
            raise ctx.source.error(f"affordances.{key}", "expected a description string")
        affordances[key] = Concept(key, "affordances", key, text)
    ctx.sections["affordances"] = affordances
    _placeholders(ctx)
    for section in ("categories", "packagings", "materials", "forms"):
        ctx.sections[section] = {_key(e): _concept(ctx, e, section) for e in ctx.entries(section)}
    statics = {}
    for section, suffix in (("objects", "o"), ("agents", "i"), ("scene", "l")):
        statics[section] = {
            f"{_key(e)}.{suffix}": _static(ctx, e, section, suffix) for e in ctx.entries(section)
        }
    ctx.sections["beverages"] = {_key(e): _beverage(ctx, e) for e in ctx.entries("beverages")}
    return {
        "meta": dict(Entry(ctx.source, "meta", ctx.data.get("meta", {})).table),
        "placeholders": dict(ctx.values),
        "initial_facts": _initial_facts(ctx),
        **{s: ctx.sections[s] for s in ("affordances", "categories", "forms", "packagings")},
        "materials": ctx.sections["materials"],
        **statics,
        "beverages": ctx.sections["beverages"],
    }


def _placeholders(ctx: Context) -> None:
    e = Entry(ctx.source, "placeholders", ctx.data.get("placeholders", {}))
    for key in e.table:
        value = e.text(key)
        if is_beverage_placeholder(key):
            e.fail(key, f"'{key}' is reserved: it names the template's beverage")
        ctx.known_entity(e, key, value)
        ctx.values[key] = value


def _concept(ctx: Context, e: Entry, section: str) -> Concept:
    affordances = ctx.sections["affordances"]
    if section == "forms":
        e.only((*_CONCEPT_FIELDS, "particle_radius", "particles_per_dose", "phase", "carbonated"))
        phase, carbonated = form_phase(e, _key(e))
        return Form(
            _key(e),
            section,
            e.text("label"),
            e.text("description", ""),
            relations=ctx.relations(e),
            properties=e.properties(),
            particle_radius=e.number("particle_radius", "m"),
            particles_per_dose=e.integer("particles_per_dose"),
            phase=phase,
            carbonated=carbonated,
        )
    if section == "packagings":
        e.only((*_CONCEPT_FIELDS, "affords", "container"))
        return Packaging(
            _key(e),
            section,
            e.text("label"),
            e.text("description", ""),
            e.choices("affords", affordances, "affordance", ()),
            ctx.relations(e),
            e.properties(),
            container=packaging_container(e, _key(e)),
        )
    e.only(_CONCEPT_FIELDS)
    return Concept(
        _key(e),
        section,
        e.text("label"),
        e.text("description", ""),
        e.choices("affords", affordances, "affordance", ()),
        ctx.relations(e),
        e.properties(),
    )


def _static(ctx: Context, e: Entry, section: str, suffix: str) -> StaticEntity:
    e.only(_STATIC_FIELDS)
    return StaticEntity(
        f"{_key(e)}.{suffix}",
        section,
        e.text("label"),
        e.text("description", ""),
        e.choices("affords", ctx.sections["affordances"], "affordance", ()),
        ctx.relations(e),
        e.properties(),
    )


def _beverage(ctx: Context, e: Entry) -> Beverage:
    e.only(_BEVERAGE_FIELDS)
    size = e.numbers("size", 3, "m")
    packaging = e.choice("packaging", ctx.sections["packagings"], "packaging")
    shape = e.choice("shape", SHAPES, "shape")
    container = ctx.sections["packagings"][packaging].container
    problem = check_package(container, size, shape) if container is not None else None
    if problem is not None:
        field, message = problem
        if field in ("size", "shape"):
            e.fail(field, f"packaging {packaging!r}: {message}")
        e.fail("packaging", f"{message}; fix packagings.{packaging}.container.{field}")
    return Beverage(
        key=_key(e),
        label=e.text("label"),
        category=e.choice("category", ctx.sections["categories"], "category"),
        form=e.choice("form", ctx.sections["forms"], "form"),
        packaging=packaging,
        material=e.choice("material", ctx.sections["materials"], "material"),
        size=(size[0], size[1], size[2]),
        mass=e.number("mass", "kg"),
        shape=shape,
        colour=e.colour("colour"),
        description=e.text("description", ""),
        properties=e.properties(),
        not_in_graph=_not_in_graph(e),
    )


def _not_in_graph(e: Entry) -> tuple[str, ...]:
    values = e.choices("not_in_graph", GRAPH_ATTRIBUTES, "attribute edge", ())
    if len(set(values)) != len(values):
        e.fail("not_in_graph", f"list each attribute once, got {list(values)}")
    return values


def _initial_facts(ctx: Context) -> tuple[str, ...]:
    e = Entry(ctx.source, "initial_state", ctx.data.get("initial_state", {}))
    e.only(("facts",))
    _, facts = ctx.literals(e, "facts", effect=True, beverage_ok=True)
    for text in facts:
        if text.strip().startswith("not ") or "?" in text:
            e.fail("facts", f"{text!r}: a fact must be positive and name no roles")
    return facts

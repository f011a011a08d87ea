"""The novel-object generator's vocabulary (``data/novel_vocabulary.toml``): what it draws from.

The file's header documents every field. :func:`load_vocabulary` reads and checks it on its
own; :func:`check_against` then checks it against the base catalogue whose priors a generated
catalogue keeps (known forms, new packagings and categories fully described, sizes within the
robot's physical limits, see :mod:`kg.makedrink.physical`). Every problem names the file, the
entry and the field.
"""

from __future__ import annotations

import hashlib
import re
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from kg.errors import DataFormatError
from kg.makedrink.catalogue import SHAPES, read_text
from kg.makedrink.fields import Entry, Source
from kg.makedrink.model import Catalogue
from kg.makedrink.physical import check_packaging, limits_of

#: The size ranges a packaging of each shape gives (extents x, y, z follow from them).
SHAPE_AXES: dict[str, tuple[str, ...]] = {
    "cylinder": ("diameter", "height"),
    "box": ("width", "depth", "height"),
}
GRIPS: tuple[str, ...] = ("none", "diameter", "width", "depth")
_SECTIONS = ("meta", "levels", "limits", "forms", "materials", "packagings", "categories")


def default_vocabulary_path() -> Path:
    """The packaged vocabulary, ``kg/makedrink/data/novel_vocabulary.toml``."""
    return Path(str(resources.files("kg.makedrink").joinpath("data/novel_vocabulary.toml")))


@dataclass(frozen=True)
class FormSpec:
    """A form's bulk density (kg/m^3) and label pattern (``"{name} powder"``)."""

    key: str
    bulk_density: float
    label: str


@dataclass(frozen=True)
class MaterialSpec:
    """A material's density (kg/m^3); label and description when the base lacks it."""

    key: str
    density: float
    label: str | None = None
    description: str = ""


@dataclass(frozen=True)
class PackagingSpec:
    """How packages of one kind are drawn (see the vocabulary's header).

    Attributes:
        key: The packaging key, e.g. ``can``.
        shape: ``cylinder`` or ``box``.
        ranges: Each axis of :data:`SHAPE_AXES` to its (min, max), m.
        grip: The extent the gripper closes across (:data:`GRIPS`).
        fill: Share of the outer volume the content takes.
        forms: The forms it can hold.
        walls: Material key to wall thickness, m.
        label: Label pattern, e.g. ``"canned {name}"``.
        catalogue: Its ``[packagings]`` entry, for a packaging the base lacks.
        handled_like: The base packaging whose rules it shares, for a packaging the base lacks.
    """

    key: str
    shape: str
    ranges: Mapping[str, tuple[float, float]]
    grip: str
    fill: float
    forms: tuple[str, ...]
    walls: Mapping[str, float]
    label: str
    catalogue: Mapping[str, Any] | None = None
    handled_like: str | None = None


@dataclass(frozen=True)
class CategorySpec:
    """A category's forms, colours (RGBA) and varieties; label/description if the base lacks it."""

    key: str
    forms: tuple[str, ...]
    colours: tuple[tuple[float, float, float, float], ...]
    varieties: tuple[str, ...]
    label: str | None = None
    description: str = ""


@dataclass(frozen=True)
class Vocabulary:
    """The whole vocabulary, checked on its own (see :func:`check_against` for the rest)."""

    path: Path
    sha256: str
    text_only_share: float
    partial_share: float
    stroke_margin: float  # m
    colour_jitter: float
    forms: Mapping[str, FormSpec]
    materials: Mapping[str, MaterialSpec]
    packagings: Mapping[str, PackagingSpec]
    categories: Mapping[str, CategorySpec]
    source: Source = field(repr=False, compare=False, default=None)  # type: ignore[assignment]

    def names(self, categories: list[str] | None = None) -> list[tuple[str, str]]:
        """The (category, variety) names, of the given categories (all when omitted)."""
        keys = list(self.categories) if categories is None else categories
        return [(c, v) for c in keys if c in self.categories for v in self.categories[c].varieties]

    def error(self, entry: str, message: str, field: str | None = None) -> DataFormatError:
        """A :class:`DataFormatError` naming the vocabulary file, entry and field."""
        text = f"field '{field}': {message}" if field else message
        return self.source.error(entry, text, field)


def load_vocabulary(path: str | Path | None = None) -> Vocabulary:
    """Read and check a vocabulary file (the packaged one when omitted).

    Raises:
        DataNotFoundError: If the file does not exist or is a directory.
        DataFormatError: If it is malformed, naming the entry and field.
    """
    path = Path(path) if path is not None else default_vocabulary_path()
    text = read_text(path, "novel-object vocabulary", default_vocabulary_path())
    source = Source(path, text)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise DataFormatError(path, f"TOML syntax error: {error}") from None
    for section in data:
        if section not in _SECTIONS:
            raise source.error(section, f"unknown section; known: {', '.join(_SECTIONS)}")
    levels = Entry(source, "levels", data.get("levels", {}))
    levels.only(("text_only_share", "partial_share"))
    limits = Entry(source, "limits", data.get("limits", {}))
    limits.only(("stroke_margin", "colour_jitter"))
    return Vocabulary(
        path=path,
        sha256=hashlib.sha256(text.encode("utf-8")).hexdigest(),
        text_only_share=_share(levels, "text_only_share"),
        partial_share=_share(levels, "partial_share"),
        stroke_margin=limits.number("stroke_margin", "m"),
        colour_jitter=_fraction(limits, "colour_jitter"),
        forms=_section(source, data, "forms", _form),
        materials=_section(source, data, "materials", _material),
        packagings=_section(source, data, "packagings", _packaging),
        categories=_section(source, data, "categories", _category),
        source=source,
    )


def _section(source: Source, data: Mapping[str, Any], section: str, read) -> dict[str, Any]:
    table = data.get(section)
    if not isinstance(table, dict) or not table:
        raise DataFormatError(source.path, f"missing or empty section [{section}]")
    out = {}
    for key, value in table.items():
        if not re.fullmatch(r"[a-z0-9]+(_[a-z0-9]+)*", key):
            raise source.error(f"{section}.{key}", f"bad key {key!r}: use lower-case words and _")
        out[key] = read(Entry(source, f"{section}.{key}", value), key)
    return out


def _share(e: Entry, name: str) -> float:
    value = _fraction(e, name)
    if value <= 0:
        e.fail(name, f"must be in (0, 1], got {value!r}")
    return value


def _fraction(e: Entry, name: str) -> float:
    value = e.table.get(name)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value <= 1:
        e.fail(name, f"expected a number in [0, 1], got {value!r}")
    return float(value)


def _pattern(e: Entry, name: str) -> str:
    text = e.text(name)
    if text.count("{name}") != 1 or re.search(r"\{(?!name\})", text):
        e.fail(
            name, f"expected a pattern with one {{name}}, such as '{{name}} powder', got {text!r}"
        )
    return text


def _form(e: Entry, key: str) -> FormSpec:
    e.only(("bulk_density", "label"))
    return FormSpec(key, e.number("bulk_density", "kg/m^3"), _pattern(e, "label"))


def _material(e: Entry, key: str) -> MaterialSpec:
    e.only(("density", "label", "description"))
    label = e.text("label", None) if "label" in e.table else None
    return MaterialSpec(key, e.number("density", "kg/m^3"), label, e.text("description", ""))


def _range(e: Entry, name: str) -> tuple[float, float]:
    low, high = e.numbers(name, 2, "m")
    if low > high:
        e.fail(name, f"expected [min, max] with min <= max, got {[low, high]}")
    return low, high


def _packaging(e: Entry, key: str) -> PackagingSpec:
    shape = e.choice("shape", SHAPES, "shape")
    axes = SHAPE_AXES[shape]
    fields = ("shape", *axes, "grip", "fill", "forms", "walls", "label")
    e.only((*fields, "catalogue", "handled_like"))
    grip = e.choice("grip", GRIPS, "grip")
    if grip != "none" and grip not in axes:
        e.fail("grip", f"a {shape} has no {grip!r}; use one of none, {', '.join(axes[:-1])}")
    walls = e.subtable("walls")
    if not walls:
        e.fail("walls", "list at least one material with its wall thickness (m)")
    for material in walls:
        Entry(e.source, e.entry, {f"walls.{material}": walls[material]}).number(
            f"walls.{material}", "m"
        )
    forms = e.texts("forms")
    if not forms:
        e.fail("forms", "list at least one form")
    fill = _fraction(e, "fill")
    if fill <= 0:
        e.fail("fill", "must be in (0, 1]")
    return PackagingSpec(
        key=key,
        shape=shape,
        ranges={axis: _range(e, axis) for axis in axes},
        grip=grip,
        fill=fill,
        forms=forms,
        walls={m: float(t) for m, t in walls.items()},
        label=_pattern(e, "label"),
        catalogue=e.subtable("catalogue") if "catalogue" in e.table else None,
        handled_like=e.text("handled_like") if "handled_like" in e.table else None,
    )


def _category(e: Entry, key: str) -> CategorySpec:
    e.only(("label", "description", "forms", "colours", "varieties"))
    colours = e.table.get("colours")
    if not isinstance(colours, list) or not colours:
        e.fail("colours", "expected a non-empty list of RGBA colours")
    rgba = tuple(
        Entry(e.source, e.entry, {f"colours[{i}]": c}).colour(f"colours[{i}]")
        for i, c in enumerate(colours)
    )
    varieties = e.texts("varieties")
    for variety in varieties:
        if not re.fullmatch(r"[a-z0-9]+(_[a-z0-9]+)*", variety):
            e.fail("varieties", f"bad variety {variety!r}: use lower-case words and _")
    if len(set(varieties)) != len(varieties):
        e.fail("varieties", "list each variety once")
    forms = e.texts("forms")
    if not forms:
        e.fail("forms", "list at least one form")
    return CategorySpec(
        key=key,
        forms=forms,
        colours=rgba,
        varieties=varieties,
        label=e.text("label") if "label" in e.table else None,
        description=e.text("description", ""),
    )


def check_vocabulary(vocabulary: Vocabulary, base: Catalogue) -> None:
    """Fail if the vocabulary does not fit the base catalogue or its physical limits.

    Raises:
        DataFormatError: Naming the vocabulary entry and field.
        LimitError: If the base catalogue lacks a physical limit.
    """
    limits = limits_of(base)
    for key in vocabulary.forms:
        if key not in base.forms:
            known = ", ".join(base.forms)
            raise vocabulary.error(
                f"forms.{key}", f"the base catalogue has no form {key!r}: {known}"
            )
    for key, material in vocabulary.materials.items():
        if key not in base.materials and material.label is None:
            raise vocabulary.error(f"materials.{key}", "a new material needs a label", "label")
    for key, spec in vocabulary.categories.items():
        if key not in base.categories and spec.label is None:
            raise vocabulary.error(f"categories.{key}", "a new category needs a label", "label")
        _known(vocabulary, f"categories.{key}", "forms", spec.forms, vocabulary.forms, "form")
    for key, spec in vocabulary.packagings.items():
        entry = f"packagings.{key}"
        new = key not in base.packagings
        if new and (spec.catalogue is None or spec.handled_like not in base.packagings):
            raise vocabulary.error(
                entry,
                "a packaging the base catalogue lacks needs `catalogue` (its [packagings] "
                "entry) and `handled_like` (a base packaging whose rules it shares)",
            )
        _known(vocabulary, entry, "forms", spec.forms, vocabulary.forms, "form")
        _known(vocabulary, entry, "walls", spec.walls, vocabulary.materials, "material")
        check_packaging(vocabulary, spec, limits)


def _known(
    vocabulary: Vocabulary,
    entry: str,
    field: str,
    values: Iterable[str],
    known: Mapping[str, object],
    what: str,
) -> None:
    for value in values:
        if value not in known:
            message = f"unknown {what} {value!r}; the vocabulary defines {', '.join(known)}"
            raise vocabulary.error(entry, message, field)

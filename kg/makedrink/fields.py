"""Typed reading of TOML tables with errors that name the file, line, entry and field."""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, NoReturn

from kg.errors import DataFormatError, StoreError
from kg.store.base import PropertyValue, check_properties

_HEADER = re.compile(r"^\s*\[\[?([^\[\]]+)\]\]?\s*(#.*)?$")
_INDEX = re.compile(r"^(?P<key>.*?)\[(?P<index>\d+)\]$")
_MISSING: Any = object()

#: Colour names a file may use instead of RGBA.
COLOURS: dict[str, tuple[float, float, float, float]] = {
    "white": (1.0, 1.0, 1.0, 1.0),
    "black": (0.05, 0.05, 0.05, 1.0),
    "grey": (0.5, 0.5, 0.5, 1.0),
    "silver": (0.75, 0.75, 0.78, 1.0),
    "red": (0.8, 0.1, 0.1, 1.0),
    "orange": (0.95, 0.55, 0.1, 1.0),
    "yellow": (0.95, 0.85, 0.2, 1.0),
    "green": (0.3, 0.6, 0.25, 1.0),
    "blue": (0.15, 0.35, 0.75, 1.0),
    "brown": (0.4, 0.25, 0.12, 1.0),
    "beige": (0.9, 0.85, 0.7, 1.0),
    "clear": (0.9, 0.95, 1.0, 0.3),
}


class Source:
    """A data file's path and lines, to locate entries in error messages."""

    def __init__(self, path: str | Path, text: str) -> None:
        self.path = Path(path)
        self.lines = text.splitlines()

    def error(self, entry: str | None, message: str, field: str | None = None) -> DataFormatError:
        """A :class:`DataFormatError` naming the file, line (when found) and entry."""
        line = self.line_of(entry, field) if entry else None
        return DataFormatError(self.path, message, line=line, entry=entry)

    def line_of(self, entry: str, field: str | None = None) -> int | None:
        """The 1-based line of ``entry`` (and its ``field``) in the file, best effort."""
        keys: list[tuple[str, int]] = []
        for part in [*entry.split("."), *(field.split(".") if field else [])]:
            match = _INDEX.match(part)
            keys.append((match["key"], int(match["index"])) if match else (part, 0))
        headers = [(i, _header(line)) for i, line in enumerate(self.lines)]
        for n in range(len(keys), 0, -1):
            wanted = ".".join(key for key, _ in keys[:n])
            found = [i for i, header in headers if header == wanted]
            if not found:
                continue
            start = found[min(keys[n - 1][1], len(found) - 1)]
            if n == len(keys):
                return start + 1
            key = keys[n][0]
            pattern = re.compile(rf"^\s*\"?{re.escape(key)}\"?\s*=")
            for i in range(start + 1, len(self.lines)):
                if headers[i][1] is not None:
                    break
                if pattern.match(self.lines[i]):
                    return i + 1
            return start + 1
        return None


def _header(line: str) -> str | None:
    match = _HEADER.match(line)
    if not match:
        return None
    return ".".join(p.strip().strip('"') for p in match.group(1).split("."))


class Entry:
    """One TOML table being read: typed getters that fail with the entry and field named.

    Args:
        source: The file.
        entry: The entry's dotted name, e.g. ``beverages.coffee_a``.
        table: Its content.
    """

    def __init__(self, source: Source, entry: str, table: object) -> None:
        self.source = source
        self.entry = entry
        if not isinstance(table, dict):
            raise source.error(entry, f"expected a table, got {_kind(table)}")
        self.table: dict[str, Any] = table

    def fail(self, field: str, message: str) -> NoReturn:
        """Raise a :class:`DataFormatError` for ``field``."""
        raise self.source.error(self.entry, f"field '{field}': {message}", field)

    def _value(self, field: str, default: Any) -> Any:
        if field in self.table:
            return self.table[field]
        if default is _MISSING:
            raise self.source.error(self.entry, f"missing field '{field}'")
        return default

    def text(self, field: str, default: Any = _MISSING, allow_empty: bool = False) -> str:
        """A string field."""
        value = self._value(field, default)
        if not isinstance(value, str):
            self.fail(field, f"expected a string, got {_kind(value)}")
        if not value.strip() and not allow_empty and field in self.table:
            self.fail(field, "must not be empty")
        return value

    def number(self, field: str, unit: str, default: Any = _MISSING) -> float:
        """A positive, finite number field (``unit`` is named in errors)."""
        value = self._value(field, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(field, f"expected a number ({unit}), got {_kind(value)}")
        if not math.isfinite(value) or value <= 0:
            self.fail(field, f"must be a positive number ({unit}), got {value!r}")
        return float(value)

    def integer(self, field: str, default: Any = _MISSING) -> int:
        """A positive integer field."""
        value = self._value(field, default)
        if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
            self.fail(field, f"expected a positive integer, got {_kind(value)}")
        return value

    def texts(self, field: str, default: Any = _MISSING) -> tuple[str, ...]:
        """A list-of-strings field."""
        value = self._value(field, default)
        if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
            self.fail(field, f"expected a list of strings, got {_kind(value)}")
        return tuple(value)

    def numbers(self, field: str, length: int, unit: str) -> tuple[float, ...]:
        """A list of ``length`` positive numbers."""
        value = self._value(field, _MISSING)
        ok = isinstance(value, list) and len(value) == length
        if not ok or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value):
            self.fail(field, f"expected a list of {length} numbers ({unit}), got {value!r}")
        if any(not math.isfinite(v) or v <= 0 for v in value):
            self.fail(field, f"every value must be positive ({unit}), got {value!r}")
        return tuple(float(v) for v in value)

    def subtable(self, field: str, default: Any = _MISSING) -> dict[str, Any]:
        """A table field."""
        value = self._value(field, default)
        if not isinstance(value, dict):
            self.fail(field, f"expected a table, got {_kind(value)}")
        return value

    def colour(self, field: str) -> tuple[float, float, float, float]:
        """An RGBA list in [0, 1] or a colour name of :data:`COLOURS`."""
        value = self._value(field, _MISSING)
        if isinstance(value, str):
            if value not in COLOURS:
                self.fail(field, f"unknown colour {value!r}; known: {', '.join(COLOURS)}")
            return COLOURS[value]
        ok = isinstance(value, list) and len(value) == 4
        numeric = ok and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
        if numeric and all(0.0 <= v <= 1.0 for v in value):
            return (float(value[0]), float(value[1]), float(value[2]), float(value[3]))
        self.fail(field, f"expected RGBA as 4 numbers in [0, 1] or a colour name, got {value!r}")

    def choice(self, field: str, known: Iterable[str], what: str, default: Any = _MISSING) -> str:
        """A string that must be one of ``known`` (e.g. a packaging key)."""
        value = self.text(field, default)
        known = list(known)
        if value not in known:
            self.fail(field, f"unknown {what} {value!r}; known: {', '.join(known)}")
        return value

    def choices(self, field: str, known: Iterable[str], what: str, default: Any = _MISSING):
        """A list of strings that must each be one of ``known``."""
        values = self.texts(field, default)
        known = list(known)
        for value in values:
            if value not in known:
                self.fail(field, f"unknown {what} {value!r}; known: {', '.join(known)}")
        return values

    def properties(self, field: str = "properties") -> dict[str, PropertyValue]:
        """A table of storable properties (scalars or homogeneous lists)."""
        table = dict(self.subtable(field, {}))
        if isinstance(table.get("colour"), str):
            table["colour"] = list(
                Entry(self.source, self.entry, {"c": table["colour"]}).colour("c")
            )
        try:
            return check_properties(table, self.entry)
        except StoreError as error:
            self.fail(field, str(error).removeprefix(f"{self.entry}: "))

    def only(self, allowed: Iterable[str]) -> None:
        """Fail on a field that is not in ``allowed`` (catches typos)."""
        allowed = list(allowed)
        for key in self.table:
            if key not in allowed:
                raise self.source.error(
                    self.entry, f"unknown field '{key}'; known: {', '.join(allowed)}", key
                )


def entries(source: Source, section: str, data: Mapping[str, Any]) -> list[Entry]:
    """The entries of a top-level section, each checked to be a table with a valid key."""
    value = data.get(section, {})
    if not isinstance(value, dict):
        raise source.error(section, f"expected a table of entries, got {_kind(value)}")
    found = []
    for key, table in value.items():
        check_key(source, f"{section}.{key}", key)
        found.append(Entry(source, f"{section}.{key}", table))
    return found


def check_key(source: Source, entry: str, key: str) -> None:
    """Fail unless ``key`` is letters, digits and underscores."""
    if not re.fullmatch(r"[A-Za-z0-9]+(_[A-Za-z0-9]+)*", key):
        raise source.error(
            entry,
            f"bad name {key!r}: use letters, digits and single underscores "
            "(no dots, spaces or '__')",
        )


def _kind(value: object) -> str:
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return f"a list {value!r}"
    return f"{type(value).__name__} {value!r}"

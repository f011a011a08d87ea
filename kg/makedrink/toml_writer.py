"""Write a catalogue's tables as TOML, in the layout of the packaged catalogue.

The standard library reads TOML (:mod:`tomllib`) but does not write it; this small writer
covers what a catalogue holds: strings, numbers, booleans, lists, inline tables, tables of
entries (``[beverages.coffee_a]``), nested tables (``[actions.place.by_complement.on]``) and
arrays of tables (``[[rules.Pour_Drink]]``). Output is deterministic (the mappings' order),
and :func:`dumps` round-trips: ``tomllib.loads(dumps(data)) == data``.

Example:
    >>> print(dumps({"beverages": {"x": {"label": "x", "size": [0.05, 0.05, 0.1]}}}), end="")
    [beverages.x]
    label = "x"
    size = [0.05, 0.05, 0.1]
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")
LINE_WIDTH = 100  # characters; longer lists are written one item per line


def key(name: str) -> str:
    """A TOML key: bare when it can be, else quoted."""
    return name if _BARE_KEY.match(name) else json.dumps(name, ensure_ascii=False)


def value(item: Any) -> str:
    """One TOML value, inline.

    Raises:
        TypeError: For a type TOML cannot hold here (``None``, an object).
        ValueError: For a non-finite float.
    """
    if isinstance(item, bool):
        return "true" if item else "false"
    if isinstance(item, int):
        return str(item)
    if isinstance(item, float):
        if not math.isfinite(item):
            raise ValueError(f"TOML writer: non-finite number {item!r}")
        return repr(item)
    if isinstance(item, str):
        return json.dumps(item, ensure_ascii=False)
    if isinstance(item, Mapping):
        if not item:
            return "{}"
        return "{ " + ", ".join(f"{key(k)} = {value(v)}" for k, v in item.items()) + " }"
    if isinstance(item, Sequence):
        return "[" + ", ".join(value(v) for v in item) + "]"
    raise TypeError(f"TOML writer: cannot write {type(item).__name__} {item!r}")


def _assignment(name: str, item: Any) -> str:
    line = f"{key(name)} = {value(item)}"
    if len(line) <= LINE_WIDTH or not _is_list(item) or not item:
        return line
    inner = "".join(f"  {value(v)},\n" for v in item)
    return f"{key(name)} = [\n{inner}]"


def _is_list(item: Any) -> bool:
    return isinstance(item, Sequence) and not isinstance(item, str)


def _is_table_of_tables(item: Any) -> bool:
    return (
        isinstance(item, Mapping)
        and bool(item)
        and all(isinstance(v, Mapping) and v for v in item.values())
    )


def _table(path: str, table: Mapping[str, Any], out: list[str]) -> None:
    """``[path]`` with its plain fields, then its sub-tables of tables as ``[path.sub.key]``."""
    nested = {k: v for k, v in table.items() if _is_table_of_tables(v)}
    out.append(f"[{path}]")
    out += [_assignment(k, v) for k, v in table.items() if k not in nested]
    out.append("")
    for name, sub in nested.items():
        for sub_key, sub_table in sub.items():
            _table(f"{path}.{key(name)}.{key(sub_key)}", sub_table, out)


def _is_array_of_tables(item: Any) -> bool:
    return (
        isinstance(item, Mapping)
        and bool(item)
        and all(_is_list(v) and v and all(isinstance(t, Mapping) for t in v) for v in item.values())
    )


def dumps(data: Mapping[str, Mapping[str, Any]], header: Sequence[str] = ()) -> str:
    """The TOML text of ``data``, a mapping of top-level sections.

    A section whose values are all tables is written entry by entry (``[section.entry]``); a
    section whose values are all non-empty lists of tables as arrays of tables
    (``[[section.key]]``); any other section as one table (``[section]``).

    Args:
        data: The sections, in the order to write them.
        header: Comment lines to put first (without the ``#``).
    """
    out = [f"# {line}".rstrip() for line in header]
    if out:
        out.append("")
    for section, table in data.items():
        name = key(section)
        if _is_table_of_tables(table):
            for entry, fields in table.items():
                _table(f"{name}.{key(entry)}", fields, out)
        elif _is_array_of_tables(table):
            for sub, items in table.items():
                for item in items:
                    out.append(f"[[{name}.{key(sub)}]]")
                    out += [_assignment(k, v) for k, v in item.items()]
                    out.append("")
        else:
            _table(name, table, out)
    while out and out[-1] == "":
        out.pop()
    return "\n".join(out) + "\n"

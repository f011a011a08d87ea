"""Placeholders (``{cup}``, ``{beverage}``) in the make-drink catalogue's patterns."""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence

_PLACEHOLDER = re.compile(r"\{([A-Za-z0-9_]+)\}")
_BEVERAGE_PLACEHOLDER = re.compile(r"^beverage(_[1-9][0-9]*)?$")


def is_beverage_placeholder(name: str) -> bool:
    """Whether ``name`` is ``beverage`` or ``beverage_N`` (bound per template)."""
    return bool(_BEVERAGE_PLACEHOLDER.match(name))


def placeholders_in(text: str) -> list[str]:
    """The placeholder names in ``text``, in order (``"{cup}"`` -> ``["cup"]``)."""
    return _PLACEHOLDER.findall(text)


def fill(text: str, values: Mapping[str, str], keep_unknown: bool = False) -> str:
    """Replace ``{name}`` placeholders.

    Args:
        text: Text with placeholders.
        values: Placeholder name to replacement.
        keep_unknown: Leave unknown placeholders as they are instead of failing.

    Raises:
        KeyError: On an unknown placeholder (unless ``keep_unknown``); the message names it.
    """

    def replace(match: re.Match[str]) -> str:
        name = match.group(1)
        if name in values:
            return values[name]
        if keep_unknown:
            return match.group(0)
        raise KeyError(f"unknown placeholder {{{name}}}; known: {', '.join(sorted(values))}")

    return _PLACEHOLDER.sub(replace, text)


def beverage_values(keys: Sequence[str]) -> dict[str, str]:
    """The beverage placeholders of a template: ``beverage`` and ``beverage_1`` ... ``_N``."""
    values = {f"beverage_{i}": f"{key}.o" for i, key in enumerate(keys, start=1)}
    if keys:
        values["beverage"] = f"{keys[0]}.o"
    return values


def object_title(key: str) -> str:
    """The object part of a task name, e.g. ``coffee_a`` -> ``Coffee_a``.

    Words of more than one character are capitalised (``bottled_cola`` -> ``Bottled_Cola``).
    """
    return "_".join(w[:1].upper() + w[1:] if len(w) > 1 else w for w in key.split("_"))

"""The discourse state of a how-to: what is held, where things are, what containers hold.

The grounding (:mod:`kg.update.ground`) follows the steps through this state: it starts from
the knowledge base (``on`` and ``with`` edges) and each grounded action changes it by the
action concept's ``post`` literals (``holding(?object)``, ``not at(?object, ?complement)``,
``contains(?complement, ?contents)``), or, where the knowledge base gives none, by the
concept's name (``take``-like concepts put the object in the hand, ``place``-like ones take it
out). Literals are read from the text the make-drink builder stores (``affords(?object,
graspable)``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

LITERAL = re.compile(r"^(not\s+)?(\w+)\(\s*([^,)]+)\s*(?:,\s*([^)]+?)\s*)?\)$")
#: Concept stems that take an object into the hand / put it down, when no ``post`` says so.
TAKE_LIKE = frozenset({"pick", "take", "grab", "lift", "pick_up", "remove"})
PUT_LIKE = frozenset({"place", "put", "put_away", "drop", "release", "insert"})


Literal = tuple[bool, str, str, str | None]


@dataclass
class State:
    """What the text has done so far: held object, locations, origins, contents, last object."""

    held: str | None = None
    location: dict[str, str] = field(default_factory=dict)
    origin: dict[str, str] = field(default_factory=dict)
    contents: dict[str, set[str]] = field(default_factory=dict)
    last: str | None = None


def literals(values: object) -> list[Literal]:
    """Parse literals such as ``not at(?object, ?complement)`` (others are skipped)."""
    out = []
    for text in values if isinstance(values, list) else []:
        match = LITERAL.match(str(text).strip())
        if match:
            negated, name, a, b = match.groups()
            out.append((bool(negated), name, a.strip(), b.strip() if b else None))
    return out


def advance(stem: str, props: dict, obj: str | None, complements: list, state: State) -> None:
    """Apply a grounded action to the state (its ``post`` literals, or its name's effect)."""
    target = complements[0][1] if complements else None
    relation = complements[0][0] if complements else None
    post = literals(props.get("post")) + literals(props.get(f"post_{relation}"))
    moved = set(state.contents.get(obj, set())) if obj else set()
    if not post:  # no postconditions in the KB: the concept's name decides
        if stem in TAKE_LIKE and obj:
            post = [(False, "holding", "?object", None)]
            if target:
                post.append((True, "at", "?object", "?complement"))
        elif stem in PUT_LIKE and obj:
            post = [(True, "holding", "?object", None), (False, "at", "?object", "?complement")]
    values = {"?object": obj, "?complement": target}
    for negated, name, a, b in post:
        x, y = values.get(a, a), values.get(b, b) if b else None
        if name == "holding" and x:
            state.held = None if negated else x
        elif name == "at" and x:
            if negated:
                state.origin[x] = state.location.pop(x, y or "")
            elif y:
                state.location[x] = y
        elif name == "contains" and x and not negated and b == "?contents":
            state.contents.setdefault(x, set()).update(moved | ({obj} if obj else set()))
    if obj:
        state.last = obj

"""The symbolic predicate vocabulary of the make-drink knowledge, and a small evaluator.

Action pre- and postconditions, task goals and initial states are lists of literals such as
``"holding(?object)"`` or ``"not contains(?object, *)"`` (the grammar and meaning are documented
in the header of ``data/make_drink.toml``). This module parses them into :class:`Literal` and
evaluates them over a :class:`State`, a set of ground facts plus the static ``affords`` facts.

Example:
    >>> state = State.of(["at(cup.o, production_area.l)"], {"cup.o": {"graspable"}})
    >>> holds(parse_literal("affords(?object, graspable)"), state, {"?object": "cup.o"})
    True
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

#: Each predicate and its number of arguments.
PREDICATES: dict[str, int] = {
    "hand_empty": 0,
    "holding": 1,
    "at": 2,
    "contains": 2,
    "mixed": 1,
    "affords": 2,
}
#: Predicates read from the catalogue, never changed by an action.
STATIC_PREDICATES: frozenset[str] = frozenset({"affords"})
#: Predicates computed from other facts (``hand_empty``: no ``holding`` fact).
DERIVED_PREDICATES: frozenset[str] = frozenset({"hand_empty"})
#: The roles a step binds (``?contents`` only in postconditions).
STEP_ROLES: tuple[str, ...] = ("?subject", "?object", "?complement")
CONTENTS = "?contents"
WILDCARD = "*"

_LITERAL = re.compile(r"^(?P<neg>not\s+)?(?P<pred>[a-z_]+)\s*(?:\((?P<args>[^()]*)\))?$")
_ARGUMENT = re.compile(r"^(\?[a-z_]+|\*|[A-Za-z0-9_]+(\.[oilats])?)$")

Fact = tuple[str, ...]


class PredicateError(ValueError):
    """A literal that does not follow the predicate grammar, or cannot be evaluated."""


@dataclass(frozen=True)
class Literal:
    """One parsed literal.

    Attributes:
        predicate: The predicate name, e.g. ``holding``.
        args: Its arguments: constants, step roles (``?object``) or ``*``.
        negated: Whether the literal is ``not ...``.
    """

    predicate: str
    args: tuple[str, ...] = ()
    negated: bool = False

    def __str__(self) -> str:
        text = self.predicate if not self.args else f"{self.predicate}({', '.join(self.args)})"
        return f"not {text}" if self.negated else text


def parse_literal(text: str, *, effect: bool = False) -> Literal:
    """Parse one literal and check it against the vocabulary.

    Args:
        text: E.g. ``"contains(?complement, ?contents)"``.
        effect: Whether the literal is a postcondition (allows ``?contents``; forbids static
            and derived predicates and, in added facts, ``*``).

    Returns:
        The literal.

    Raises:
        PredicateError: Naming what is wrong.
    """
    if not isinstance(text, str):
        raise PredicateError(f"a literal must be a string, got {type(text).__name__}")
    match = _LITERAL.match(text.strip())
    if not match:
        raise PredicateError(f"cannot parse literal {text!r}; expected 'pred(arg, ...)'")
    predicate, negated = match["pred"], bool(match["neg"])
    if predicate not in PREDICATES:
        raise PredicateError(
            f"unknown predicate {predicate!r} in {text!r}; known: {', '.join(PREDICATES)}"
        )
    raw = match["args"]
    args = tuple(a.strip() for a in raw.split(",")) if raw and raw.strip() else ()
    if len(args) != PREDICATES[predicate]:
        raise PredicateError(
            f"{predicate!r} takes {PREDICATES[predicate]} argument(s), got {len(args)} in {text!r}"
        )
    for arg in args:
        if not _ARGUMENT.match(arg):
            raise PredicateError(f"bad argument {arg!r} in {text!r}")
        if arg.startswith("?") and arg not in (*STEP_ROLES, CONTENTS):
            raise PredicateError(
                f"unknown role {arg!r} in {text!r}; roles: {', '.join((*STEP_ROLES, CONTENTS))}"
            )
    if effect:
        if predicate in STATIC_PREDICATES | DERIVED_PREDICATES:
            raise PredicateError(f"{predicate!r} cannot be changed by an action ({text!r})")
        if not negated and WILDCARD in args:
            raise PredicateError(f"an added fact cannot contain '*' ({text!r})")
    elif CONTENTS in args:
        raise PredicateError(f"{CONTENTS} may only appear in postconditions ({text!r})")
    return Literal(predicate, args, negated)


@dataclass(frozen=True)
class State:
    """A symbolic state: dynamic ground facts plus static affordances.

    Attributes:
        facts: Ground facts such as ``("at", "cup.o", "production_area.l")``.
        affordances: Each entity's affordances (static ``affords`` facts).
    """

    facts: frozenset[Fact]
    affordances: Mapping[str, frozenset[str]]

    @classmethod
    def of(cls, facts: Iterable[str], affordances: Mapping[str, Iterable[str]]) -> State:
        """Build a state from ground literals such as ``"at(cup.o, production_area.l)"``.

        Raises:
            PredicateError: If a fact is not a positive, ground, dynamic literal.
        """
        parsed = set()
        for text in facts:
            literal = parse_literal(text, effect=True)
            if literal.negated or any(a.startswith("?") for a in literal.args):
                raise PredicateError(f"a fact must be positive and ground, got {text!r}")
            parsed.add((literal.predicate, *literal.args))
        return cls(frozenset(parsed), {k: frozenset(v) for k, v in affordances.items()})

    def contents(self, container: str) -> list[str]:
        """The substances ``container`` holds, sorted."""
        return sorted(f[2] for f in self.facts if f[0] == "contains" and f[1] == container)

    def describe(self) -> list[str]:
        """The dynamic facts as sorted literal strings."""
        return sorted(f"{f[0]}({', '.join(f[1:])})" for f in self.facts)


def _bind(literal: Literal, bindings: Mapping[str, str]) -> tuple[str, ...]:
    bound = []
    for arg in literal.args:
        if arg.startswith("?"):
            if arg not in bindings:
                raise PredicateError(f"role {arg} of {literal} is not bound by this step")
            bound.append(bindings[arg])
        else:
            bound.append(arg)
    return tuple(bound)


def _matches(fact: Fact, pattern: Fact) -> bool:
    return len(fact) == len(pattern) and all(
        p in (WILDCARD, f) for f, p in zip(fact, pattern, strict=True)
    )


def holds(literal: Literal, state: State, bindings: Mapping[str, str]) -> bool:
    """Whether a precondition literal holds in a state, with step roles bound.

    Args:
        literal: A precondition literal.
        state: The state.
        bindings: Role to entity, e.g. ``{"?object": "cup.o"}``.

    Returns:
        The truth value (``not`` literals: no matching fact exists).
    """
    args = _bind(literal, bindings)
    if literal.predicate == "hand_empty":
        value = not any(f[0] == "holding" for f in state.facts)
    elif literal.predicate == "affords":
        entity, affordance = args
        names = list(state.affordances) if entity == WILDCARD else [entity]
        value = any(
            bool(state.affordances.get(name))
            if affordance == WILDCARD
            else affordance in state.affordances.get(name, ())
            for name in names
        )
    else:
        pattern = (literal.predicate, *args)
        value = any(_matches(fact, pattern) for fact in state.facts)
    return value != literal.negated


def apply(
    state: State,
    pre: Iterable[Literal],
    post: Iterable[Literal],
    bindings: Mapping[str, str],
) -> State:
    """Check the preconditions and return the state after the postconditions.

    Args:
        state: The state before the step.
        pre: Precondition literals.
        post: Postcondition literals.
        bindings: The step's roles (``?subject``, ``?object``, ``?complement``).

    Returns:
        The new state.

    Raises:
        PredicateError: Naming the first precondition that fails.
    """
    for literal in pre:
        if not holds(literal, state, bindings):
            raise PredicateError(f"precondition {literal} fails")
    contents = state.contents(bindings.get("?object", ""))
    facts = set(state.facts)
    post = list(post)
    for literal in (item for item in post if item.negated):
        pattern = (literal.predicate, *_bind(literal, bindings))
        facts = {fact for fact in facts if not _matches(fact, pattern)}
    for literal in (item for item in post if not item.negated):
        if CONTENTS in literal.args:
            for substance in contents:
                facts.add((literal.predicate, *_bind(literal, {**bindings, CONTENTS: substance})))
        else:
            facts.add((literal.predicate, *_bind(literal, bindings)))
    return State(frozenset(facts), state.affordances)


def unmet(goal: Iterable[Literal], state: State) -> list[Literal]:
    """Return the goal literals that do not hold in ``state`` (empty: goal reached)."""
    return [literal for literal in goal if not holds(literal, state, {})]

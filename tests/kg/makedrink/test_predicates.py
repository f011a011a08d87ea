from __future__ import annotations

import re

import pytest

from kg.makedrink.predicates import (
    Literal,
    PredicateError,
    State,
    apply,
    holds,
    parse_literal,
    unmet,
)


def test_parse_round_trip() -> None:
    for text in ("hand_empty", "holding(?object)", "not contains(?object, *)", "at(cup.o, x.l)"):
        assert str(parse_literal(text)) == text
    assert parse_literal("not mixed(cup.o)") == Literal("mixed", ("cup.o",), negated=True)


@pytest.mark.parametrize(
    ("text", "effect", "message"),
    [
        ("holding", False, "takes 1 argument"),
        ("grasp(?object)", False, "unknown predicate 'grasp'"),
        ("holding(?thing)", False, "unknown role '?thing'"),
        ("holding(a b)", False, "bad argument"),
        ("contains(?complement, ?contents)", False, "only appear in postconditions"),
        ("affords(?object, graspable)", True, "cannot be changed by an action"),
        ("hand_empty", True, "cannot be changed by an action"),
        ("holding(*)", True, "cannot contain '*'"),
        ("holding(?object", False, "cannot parse"),
    ],
)
def test_parse_errors(text: str, effect: bool, message: str) -> None:
    with pytest.raises(PredicateError, match=re.escape(message)):
        parse_literal(text, effect=effect)


def _state() -> State:
    return State.of(
        ["at(jar.o, shelf.l)", "contains(jar.o, sugar.o)"],
        {"jar.o": {"graspable", "pourable"}, "cup.o": {"receptacle"}},
    )


def test_holds_and_wildcards() -> None:
    state = _state()
    roles = {"?object": "jar.o", "?complement": "shelf.l"}
    assert holds(parse_literal("hand_empty"), state, roles)
    assert holds(parse_literal("at(?object, ?complement)"), state, roles)
    assert holds(parse_literal("contains(?object, *)"), state, roles)
    assert holds(parse_literal("not contains(cup.o, *)"), state, roles)
    assert holds(parse_literal("affords(?object, pourable)"), state, roles)
    assert not holds(parse_literal("affords(cup.o, pourable)"), state, roles)
    assert holds(parse_literal("affords(cup.o, *)"), state, roles)
    with pytest.raises(PredicateError, match="not bound"):
        holds(parse_literal("holding(?subject)"), state, roles)


def test_apply_deletes_then_adds_with_contents() -> None:
    state = _state()
    pick = apply(
        state,
        [parse_literal("hand_empty"), parse_literal("at(?object, ?complement)")],
        [parse_literal("holding(?object)"), parse_literal("not at(?object, ?complement)")],
        {"?object": "jar.o", "?complement": "shelf.l"},
    )
    assert pick.describe() == ["contains(jar.o, sugar.o)", "holding(jar.o)"]
    pour = apply(
        pick,
        [parse_literal("holding(?object)")],
        [
            parse_literal("contains(?complement, ?contents)", effect=True),
            parse_literal("not contains(?object, *)", effect=True),
        ],
        {"?object": "jar.o", "?complement": "cup.o"},
    )
    assert pour.describe() == ["contains(cup.o, sugar.o)", "holding(jar.o)"]
    assert unmet(
        [parse_literal("contains(cup.o, sugar.o)"), parse_literal("hand_empty")], pour
    ) == [parse_literal("hand_empty")]
    with pytest.raises(PredicateError, match="precondition hand_empty fails"):
        apply(pour, [parse_literal("hand_empty")], [], {})


def test_state_facts_must_be_ground() -> None:
    with pytest.raises(PredicateError, match="positive and ground"):
        State.of(["holding(?object)"], {})

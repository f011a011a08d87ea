"""The clause parser of the rules extractor: actions, objects, complements by token position."""

from __future__ import annotations

import pytest

from kg.update.text import parse, sentences, tokenize


def _read(text):
    return [
        (c.lemma, [o.text for o in c.objects], [(p, ph.text) for p, ph in c.complements])
        for c in parse(tokenize(text))
    ]


@pytest.mark.usefixtures("wordnet")
@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("Place 1 tea bag in your teacup.", [("place", ["tea bag"], [("in", "teacup")])]),
        (
            "Pick up the kettle and pour the hot water into the cup.",
            [("pick up", ["kettle"], []), ("pour", ["water"], [("into", "cup")])],
        ),
        ("Give it a gentle swirl over the tray.", [("swirl", ["it"], [("over", "tray")])]),
        (
            "Scoop a heaped spoonful of coffee out of the jar.",
            [("scoop", ["coffee"], [("out of", "jar")])],
        ),
        (
            "Add the potatoes, ham, and garlic salt to the soup.",
            [("add", ["potatoes", "ham", "garlic salt"], [("to", "soup")])],
        ),
        (
            "Use a push broom to spread the litter over the stain.",
            [("use", ["push broom"], []), ("spread", ["litter"], [("over", "stain")])],
        ),
        ("Put the spoon back.", [("put", ["spoon"], [])]),
        ("Heat the soup on low for 10 minutes.", [("heat", ["soup"], [("on", "low")])]),
        (
            "Bring 1 cup (240 mL) of water to a boil in a pot.",
            [("bring", ["water"], [("to", "boil"), ("in", "pot")])],
        ),
        ("Stir the milk until smooth.", [("stir", ["milk"], [])]),
        (
            "Empty the catch can with each oil change.",
            [("empty", ["catch can"], [("with", "oil change")])],
        ),
    ],
)
def test_clauses(text, expected):
    assert _read(text) == expected


@pytest.mark.usefixtures("wordnet")
def test_positions_and_negation():
    tokens = tokenize("Gently stir the tea, but do not squeeze the bag.")
    clauses = parse(tokens)
    assert [tokens[c.verb] for c in clauses] == ["stir", "squeeze"]
    assert [c.negated for c in clauses] == [False, True]
    assert tokens[clauses[0].objects[0].start] == "tea"
    assert clauses[1].back is False
    assert parse(tokenize("Put the spoon back."))[0].back


def test_sentences_and_tokens():
    assert tokenize("Don't stir the cola's fizz.") == [
        "Don't",
        "stir",
        "the",
        "cola's",
        "fizz",
        ".",
    ]
    assert len(sentences("Lift the cup. Swirl it! Put it down")) == 3
    assert parse([]) == []

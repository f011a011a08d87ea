"""Steps written as describe() prints them parse back into the same steps."""

from __future__ import annotations

import pytest

from kg.makedrink import load_catalogue
from kg.makedrink.oracle import ground_truth
from skillkg_env.execution.steps import StepSyntaxError, check_steps, parse_step, parse_steps


@pytest.fixture(scope="module")
def catalogue():
    return load_catalogue()


def test_every_ground_truth_round_trips_through_its_text(catalogue) -> None:
    for template in catalogue.templates.values():
        steps = ground_truth(catalogue, template)
        text = "\n".join(step.describe() for step in steps)
        parsed = parse_steps(text)
        assert [p.describe() for p in parsed] == [s.describe() for s in steps]
        assert [(p.concept, p.subject, p.object, p.complements) for p in parsed] == [
            (s.concept, s.subject, s.object, s.complements) for s in steps
        ]
        check_steps(catalogue, template, parsed)


def test_separators_comments_and_blank_lines() -> None:
    text = (
        "# make it\npick(ur5.i, cup.o, from production_area.l);  \n\n place(ur5.i, cup.o, on x.l)"
    )
    assert [s.concept for s in parse_steps(text)] == ["pick.a", "place.a"]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("pick ur5.i", "does not parse"),
        ("pick(ur5.i, cup)", "'cup' is neither an entity name"),
        ("pick(ur5.i, from a.l, cup.o)", "comes after the complements"),
        ("pick(ur5.i, cup.o, spoon.o)", "more than one object"),
        ("pick(ur5.i, cup.o, from area)", "'area' is no entity name"),
    ],
)
def test_a_step_that_does_not_parse_says_how(text, message) -> None:
    with pytest.raises(StepSyntaxError, match=message):
        parse_step(text)


def test_no_step_is_an_error() -> None:
    with pytest.raises(StepSyntaxError, match="no step given"):
        parse_steps("# nothing\n;\n")


def test_steps_that_do_not_fit_the_task_name_the_fix(catalogue) -> None:
    template = catalogue.template("Pour_Tea_a")
    with pytest.raises(StepSyntaxError, match=r"step 1 .*unknown action 'fly'; known: "):
        check_steps(catalogue, template, parse_steps("fly(ur5.i, tea_a.o)"))
    with pytest.raises(StepSyntaxError, match=r"'coffee_a.o' is not an entity of Pour_Tea_a"):
        check_steps(catalogue, template, parse_steps("pick(ur5.i, coffee_a.o, from cup.o)"))
    with pytest.raises(StepSyntaxError, match=r"pick needs an object"):
        check_steps(catalogue, template, parse_steps("pick(ur5.i)"))

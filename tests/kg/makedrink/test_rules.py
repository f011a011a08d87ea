from __future__ import annotations

import re

import pytest

from kg.makedrink import (
    NoRuleError,
    RuleError,
    check_sequence,
    ground_truth,
    ground_truth_for,
    plan_for,
    plan_template,
)
from kg.makedrink.oracle import transferred
from kg.makedrink.rules import goal, initial_state, template_name
from kg.store.base import signatures


def _described(steps) -> list[str]:
    return [step.describe() for step in steps]


def test_pour_soda_a_by_hand(catalogue) -> None:
    assert _described(ground_truth(catalogue, "Pour_Soda_a")) == [
        "pick(ur5.i, soda_a.o, from material_area_1.l)",
        "pour(ur5.i, soda_a.o, into cup.o)",
        "place(ur5.i, soda_a.o, on material_area_1.l)",
    ]


def test_make_coffee_a_by_hand(catalogue) -> None:
    plan = plan_template(catalogue, "Make_Coffee_a")
    assert _described(plan.steps) == [
        "pick(ur5.i, spoon.o, from stirring_area.l)",
        "scoop(ur5.i, coffee_a.o, with spoon.o)",
        "pour(ur5.i, spoon.o, into cup.o)",
        "place(ur5.i, spoon.o, on stirring_area.l)",
        "pick(ur5.i, kettle.o, from material_area_2.l)",
        "pour(ur5.i, kettle.o, into cup.o)",
        "place(ur5.i, kettle.o, on material_area_2.l)",
        "pick(ur5.i, spoon.o, from stirring_area.l)",
        "stir(ur5.i, spoon.o, in cup.o)",
        "place(ur5.i, spoon.o, on stirring_area.l)",
    ]
    assert plan.skill is None
    assert [(p.name, p.skill, len(p.steps)) for p in plan.parts] == [
        ("Make_Coffee_a__Pour_Coffee_a.t", "Scoop_Into_Cup.s", 4),
        ("Make_Coffee_a__Pour_Water_Coffee_a.t", "Pour_Water.s", 3),
        ("Make_Coffee_a__Stir_Coffee_a.t", "Stir_With_Spoon.s", 3),
    ]
    # the sub-tasks share the parent's action entities
    assert [s for p in plan.parts for s in p.steps] == list(plan.steps)


def test_make_tea_a_and_stir_routes(catalogue) -> None:
    assert _described(ground_truth(catalogue, "Make_Tea_a"))[:2] == [
        "pick(ur5.i, tea_a.o, from material_area_1.l)",
        "place(ur5.i, tea_a.o, in cup.o)",
    ]
    assert _described(ground_truth(catalogue, "Stir_Tea_a")) == [
        "pick(ur5.i, tea_a.o, from cup.o)",
        "dip(ur5.i, tea_a.o, in cup.o)",
        "place(ur5.i, tea_a.o, on stirring_area.l)",
    ]
    assert plan_template(catalogue, "Stir_Soda_c").skill == "Swirl_Cup.s"
    assert plan_template(catalogue, "Stir_Milk_a").skill == "Stir_With_Spoon.s"
    assert plan_template(catalogue, "Pour_Milk_c").skill == "Pour_From_Container.s"


def test_misleading_categories_follow_packaging(catalogue) -> None:
    skill = {t.key: plan_template(catalogue, t).skill for t in catalogue.templates.values()}
    assert skill["Pour_Coffee_c"] == skill["Pour_Tea_a"] == "Drop_Into_Cup.s"
    assert skill["Stir_Milk_e"] == skill["Stir_Soda_c"] == "Swirl_Cup.s"
    assert skill["Pour_Tea_d"] == skill["Pour_Milk_b"] == skill["Pour_Coffee_a"]
    assert skill["Pour_Soda_d"] == skill["Pour_Coffee_e"] == "Pour_From_Container.s"


def test_names_are_deterministic_and_unique(catalogue) -> None:
    first = ground_truth(catalogue, "Make_Coffee_a")
    assert first == ground_truth(catalogue, "Make_Coffee_a")
    names = [s.name for t in catalogue.templates.values() for s in ground_truth(catalogue, t)]
    assert len(names) == len(set(names))
    assert (
        ground_truth(catalogue, "Pour_Soda_a")[0].name
        != ground_truth(catalogue, "Pour_Coffee_e")[0].name
    )


def test_ground_truth_for_any_pair(catalogue) -> None:
    assert template_name(catalogue, "Stir_Drink", "bottled_cola") == "Stir_Bottled_Cola"
    steps = ground_truth_for(catalogue, "Pour_Drink", "soda_c")
    assert signatures(steps) == signatures(
        [*ground_truth_for(catalogue, "Pour_Drink.t", "soda_c.o")]
    )
    assert steps[0].describe() == "pick(ur5.i, soda_c.o, from material_area_1.l)"
    assert plan_for(catalogue, "Pour_Drink", "coffee_e").name == "Pour_Coffee_e.t"
    # same (type, beverage) as a catalogue template -> same sequence and names
    assert ground_truth_for(catalogue, "Pour_Drink", "coffee_e") == ground_truth(
        catalogue, "Pour_Coffee_e"
    )
    with pytest.raises(NoRuleError, match="covers beverage 'soda_a'"):
        ground_truth_for(catalogue, "Make_Drink", "soda_a")  # liquids are not "made"
    with pytest.raises(KeyError, match="unknown task type"):
        ground_truth_for(catalogue, "Shake_Drink", "soda_a")
    with pytest.raises(KeyError, match="unknown beverage"):
        ground_truth_for(catalogue, "Pour_Drink", "soda_z")


def test_every_template_reaches_its_goal(catalogue) -> None:
    for tpl in catalogue.templates.values():
        assert check_sequence(catalogue, tpl, ground_truth(catalogue, tpl)) == []


def test_initial_state_and_goal(catalogue) -> None:
    pour = initial_state(catalogue, "Pour_Tea_a").describe()
    assert "at(tea_a.o, material_area_1.l)" in pour and "contains(kettle.o, water.o)" in pour
    stir = initial_state(catalogue, "Stir_Tea_a").describe()
    assert {"at(tea_a.o, cup.o)", "contains(cup.o, water.o)", "contains(cup.o, tea_a.o)"} <= set(
        stir
    )
    stir_liquid = initial_state(catalogue, "Stir_Milk_a").describe()
    assert (
        "contains(cup.o, milk_a.o)" in stir_liquid and "contains(cup.o, water.o)" not in stir_liquid
    )
    assert goal(catalogue, "Make_Coffee_a") == [
        "contains(cup.o, coffee_a.o)", "contains(cup.o, water.o)", "mixed(cup.o)", "hand_empty",
    ]  # fmt: skip


def test_wrong_sequences_fail_symbolically(catalogue) -> None:
    # a jar cannot be picked and poured like a can ...
    prior, test = catalogue.template("Pour_Soda_a"), catalogue.template("Pour_Tea_d")
    with pytest.raises(RuleError, match=re.escape("affords(?object, graspable) fails")):
        check_sequence(catalogue, test, transferred(catalogue, prior, test))
    # ... and a drink made without water misses the goal
    make = ground_truth(catalogue, "Make_Coffee_a")
    assert check_sequence(catalogue, "Make_Coffee_a", make[:4] + make[7:]) == [
        "contains(cup.o, water.o)"
    ]


def _contiguous(part: tuple, whole: tuple) -> bool:
    return any(whole[i : i + len(part)] == part for i in range(len(whole) - len(part) + 1))


def test_no_leakage(catalogue) -> None:
    """No prior holds a test's ground truth (as a sub-task or a run of steps) on its beverage."""
    for test in catalogue.tests():
        truth = signatures(ground_truth(catalogue, test))
        for prior in catalogue.priors():
            if prior.beverages != test.beverages:
                continue
            plan = plan_template(catalogue, prior)
            assert not _contiguous(truth, signatures(plan.steps)), (prior.key, test.key)
            pending = list(plan.parts)
            while pending:
                sub = pending.pop()
                pending += sub.parts
                assert signatures(sub.steps) != truth, (prior.key, sub.name, test.key)


def test_no_leakage_detects_a_leak(catalogue) -> None:
    """The check above would fire if Make_Coffee_d were a prior (it holds Pour_Coffee_d)."""
    truth = signatures(ground_truth(catalogue, "Pour_Coffee_d"))
    plan = plan_template(catalogue, "Make_Coffee_d")
    assert _contiguous(truth, signatures(plan.steps))
    assert signatures(plan.parts[0].steps) == truth

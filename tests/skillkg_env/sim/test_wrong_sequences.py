"""Wrong sequences fail from what happened in physics, for the reason they name; right ones pass.

Each row of :data:`TABLE` is a task, a sequence written as ``describe()`` prints it, and what
must come of it: ``None`` (the drink is made) or the failure reason's kind and a part of its
detail. The short rows run by default; the long ones are marked slow
(``pytest -m slow tests/skillkg_env/sim/test_wrong_sequences.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from kg.makedrink import load_catalogue
from skillkg_env.execution import ExecutorContext
from skillkg_env.execution.steps import check_steps, parse_steps
from skillkg_env.sim.executor import PhysicsExecutor
from skillkg_env.sim.goals.calibrate import SACHET, STIR, SWIRL, WATER

BAG_IN = "pick(ur5.i, tea_a.o, from material_area_1.l); place(ur5.i, tea_a.o, in cup.o)"
BAG_OUT = "pick(ur5.i, tea_a.o, from cup.o); place(ur5.i, tea_a.o, on stirring_area.l)"


@dataclass(frozen=True)
class Row:
    """A sequence and what must come of it.

    Attributes:
        name: The row's id.
        task: The template the sequence runs for.
        steps: The sequence (``;`` between steps).
        reason: ``None`` (it must succeed) or ``(kind, detail)``: the failure reason starts with
            ``kind`` and contains ``detail``.
        decided_by: What must have decided it (``step``, ``measured``, ``rule``).
        slow: A long one (deselected by default).
    """

    name: str
    task: str
    steps: str
    reason: tuple[str, str] | None
    decided_by: tuple[str, ...]
    slow: bool = True


TABLE = (
    Row(
        "dry stir before the water",
        "Make_Coffee_b",
        f"{SACHET}; {STIR}; {WATER}",
        ("goal_not_met", "not mixed"),
        ("measured",),
    ),
    Row(
        "scoop from a bottle",
        "Pour_Tea_e",
        "pick(ur5.i, spoon.o, from stirring_area.l); scoop(ur5.i, tea_e.o, with spoon.o); "
        "pour(ur5.i, spoon.o, into cup.o); place(ur5.i, spoon.o, on stirring_area.l)",
        ("nothing_scooped", "nothing in spoon's bowl as it left tea_e"),
        ("step",),
        slow=False,
    ),
    Row(
        "a can's sequence on a tea bag",
        "Pour_Tea_a",
        "pick(ur5.i, tea_a.o, from material_area_1.l); pour(ur5.i, tea_a.o, into cup.o); "
        "place(ur5.i, tea_a.o, on material_area_1.l)",
        ("goal_not_met", "tea_a.o is not in the cup"),
        ("measured",),
        slow=False,
    ),
    Row(
        "a jar poured like a can",
        "Pour_Coffee_a",
        "pick(ur5.i, coffee_a.o, from material_area_1.l); pour(ur5.i, coffee_a.o, into cup.o); "
        "place(ur5.i, coffee_a.o, on material_area_1.l)",
        ("goal_not_met", "no spoonful of coffee_a.o was lifted"),
        ("measured",),
    ),
    Row(
        "no dip for a tea bag that never touched water",
        "Make_Tea_a",
        f"{BAG_IN}; {BAG_OUT}; {WATER}",
        ("goal_not_met", "tea_a.o not steeped"),
        ("measured",),
    ),
    Row(
        "stirring a carbonated drink (a declared rule)",
        "Stir_Soda_c",
        STIR,
        ("goal_not_met", "foamed over"),
        ("rule",),
    ),
    Row("a tea bag steeped without strokes", "Stir_Tea_a", BAG_OUT, None, ("measured",), False),
    Row(
        "a bag steeped during the pour",
        "Make_Tea_a",
        f"{BAG_IN}; {WATER}; {BAG_OUT}",
        None,
        ("measured",),
    ),
    Row("a still liquid swirled", "Stir_Milk_a", SWIRL, None, ("measured",)),
    Row(
        "a powder stirred after the water",
        "Make_Coffee_b",
        f"{SACHET}; {WATER}; {STIR}",
        None,
        ("measured",),
    ),
)


@pytest.fixture(scope="module")
def executor():
    executor = PhysicsExecutor(ExecutorContext(load_catalogue(), None))
    yield executor
    executor.close()


@pytest.mark.parametrize(
    "row",
    [pytest.param(r, id=r.name, marks=[pytest.mark.slow] if r.slow else []) for r in TABLE],
)
def test_sequence_outcome(executor, row: Row) -> None:
    catalogue = executor.catalogue
    template = catalogue.template(row.task)
    steps = parse_steps(row.steps)
    check_steps(catalogue, template, steps)
    result = executor.execute(template.name, steps, seed=0)
    if row.reason is None:
        assert result.success, result.failure_reason
    else:
        kind, detail = row.reason
        assert not result.success
        assert result.failure_reason.startswith(kind), result.failure_reason
        assert detail in result.failure_reason, result.failure_reason
    assert result.decided_by == row.decided_by, (result.decided_by, result.failure_reason)
    if row.decided_by == ("rule",):
        assert result.success_measured  # every measured condition held: the rule decided

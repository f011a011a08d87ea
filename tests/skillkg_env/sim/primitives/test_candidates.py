"""The try-each-candidate-way loop shared by the primitives."""

from __future__ import annotations

import pytest

from skillkg_env.sim.motion.errors import PrimitiveError
from skillkg_env.sim.primitives.candidates import first_feasible


def planner(failing: dict[int, str]):
    tried = []

    def plan(candidate: int) -> str:
        tried.append(candidate)
        if candidate in failing:
            raise PrimitiveError(failing[candidate], f"way {candidate}")
        return f"plan {candidate}"

    return plan, tried


def test_the_first_way_that_plans_wins_and_later_ones_are_not_tried() -> None:
    plan, tried = planner({0: "ik_unreachable", 1: "plan_failed"})
    assert first_feasible(range(4), plan) == "plan 2"
    assert tried == [0, 1, 2]


def test_when_every_way_fails_the_report_chooses_the_failure() -> None:
    plan, _ = planner({0: "ik_unreachable", 1: "plan_failed"})
    with pytest.raises(PrimitiveError, match=r"^ik_unreachable: way 0$"):
        first_feasible(range(2), plan)
    with pytest.raises(PrimitiveError, match=r"^plan_failed: way 1$"):
        first_feasible(range(2), plan, report=lambda failures: failures[-1])


def test_a_failure_not_retried_on_is_raised_at_once() -> None:
    plan, tried = planner({0: "plan_failed", 1: "collision"})
    with pytest.raises(PrimitiveError, match=r"^collision: way 1$"):
        first_feasible(range(3), plan, retry_on=("ik_unreachable", "plan_failed"))
    assert tried == [0, 1]


def test_no_way_at_all_is_reported_by_the_report() -> None:
    none = PrimitiveError("ik_unreachable", "no grasp")
    with pytest.raises(PrimitiveError, match="no grasp"):
        first_feasible([], str, report=lambda failures: failures[-1] if failures else none)

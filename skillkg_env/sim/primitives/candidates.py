"""Trying a primitive's candidate ways in turn: the first whose paths can all be planned wins.

A primitive has several ways to do its job (grasps, headings of the spoon, turns of a held
object, pour directions); each is planned (IK and paths, nothing stepped) and the first that
plans completely is executed. :func:`first_feasible` is that loop; the primitives give it the
candidates in order of preference and a function that plans one. (The pick's function also
makes the approach motion: the failures it retries on come before the arm moves.)
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable
from typing import TypeVar

from skillkg_env.sim.motion.errors import PrimitiveError

Candidate = TypeVar("Candidate")
Plan = TypeVar("Plan")


def first_of(failures: list[PrimitiveError]) -> PrimitiveError:
    """Report the first candidate's failure (the most preferred way's)."""
    return failures[0]


def first_feasible(
    candidates: Iterable[Candidate],
    plan: Callable[[Candidate], Plan],
    *,
    retry_on: Collection[str] | None = None,
    report: Callable[[list[PrimitiveError]], PrimitiveError] = first_of,
) -> Plan:
    """``plan(candidate)`` for each candidate in turn; the first that does not fail wins.

    Args:
        candidates: The ways to try, most preferred first.
        plan: Plans one way (may raise :class:`PrimitiveError`); its result is returned.
        retry_on: The failure reasons after which the next candidate is tried (``None``: any);
            any other failure is raised at once.
        report: Chooses the failure to raise when every candidate failed (given them all, in
            order; it must cope with an empty list if ``candidates`` may be empty).

    Raises:
        PrimitiveError: The reported failure when no candidate could be planned.
    """
    failures: list[PrimitiveError] = []
    for candidate in candidates:
        try:
            return plan(candidate)
        except PrimitiveError as error:
            if retry_on is not None and error.reason not in retry_on:
                raise
            failures.append(error)
    raise report(failures)

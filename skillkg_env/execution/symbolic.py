"""The symbolic execution backend: the knowledge's own pre- and postconditions.

:class:`SymbolicExecutor` (``execution="symbolic"``, the default) runs each primitive's pre-
and postconditions (:mod:`kg.makedrink.predicates`) from the task's initial state
(:func:`kg.makedrink.rules.initial_state`); the task type's goal must hold at the end.
Deterministic and fast (no physics, ``sim_time_s`` is 0). Its failure kinds, besides the
common ones (:mod:`skillkg_env.execution.base`): ``precondition_failed: <literal>`` (the
literal as the knowledge states it, e.g. ``precondition_failed: affords(?object,
pourable)``) and ``invalid_complement: <action> takes one of <relations>``; ``goal_not_met``
lists the ground literals, e.g. ``goal_not_met: mixed(cup.o)``.

Example:
    >>> from kg.makedrink import build_make_drink_kb, load_catalogue
    >>> from kg.transfer import transfer
    >>> catalogue = load_catalogue()
    >>> kb = build_make_drink_kb(catalogue)
    >>> executor = SymbolicExecutor(ExecutorContext(catalogue, kb))
    >>> steps = transfer(kb, "Pour_Soda_a.t", "Pour_Coffee_e.t")
    >>> executor.execute("Pour_Coffee_e.t", steps).success
    True
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from kg.makedrink.model import Catalogue, Template
from kg.makedrink.predicates import Literal, State, apply, holds, parse_literal, unmet
from kg.makedrink.rules import goal, initial_state
from kg.store.base import ActionStep
from skillkg_env.execution.base import ExecutionResult, ExecutorContext, StepOutcome


@dataclass(frozen=True)
class _Resolved:
    """A step bound to its action's conditions (or the reason it cannot be)."""

    reason: str | None
    pre: tuple[Literal, ...] = ()
    post: tuple[Literal, ...] = ()
    bindings: tuple[tuple[str, str], ...] = ()


class SymbolicModel:
    """The knowledge's symbolic semantics of the primitives, with per-task caches.

    Args:
        catalogue: The make-drink knowledge.
    """

    def __init__(self, catalogue: Catalogue) -> None:
        self.catalogue = catalogue
        self._initial: dict[str, State] = {}
        self._goal: dict[str, tuple[Literal, ...]] = {}
        self._resolved: dict[tuple, _Resolved] = {}
        self._runs: dict[tuple, ExecutionResult] = {}

    def template(self, task: str | Template) -> Template:
        """The template of a task given by key, entity name or template."""
        return task if isinstance(task, Template) else self.catalogue.template(task)

    def initial_state(self, task: str | Template) -> State:
        """The state the task starts in (its task type's ``prepare`` parts already run)."""
        tpl = self.template(task)
        if tpl.key not in self._initial:
            self._initial[tpl.key] = initial_state(self.catalogue, tpl)
        return self._initial[tpl.key]

    def goal(self, task: str | Template) -> tuple[Literal, ...]:
        """The task's goal literals (ground)."""
        tpl = self.template(task)
        if tpl.key not in self._goal:
            self._goal[tpl.key] = tuple(parse_literal(g) for g in goal(self.catalogue, tpl))
        return self._goal[tpl.key]

    def unmet_goal(self, task: str | Template, state: State) -> tuple[str, ...]:
        """The goal literals of ``task`` that do not hold in ``state``."""
        return tuple(str(literal) for literal in unmet(self.goal(task), state))

    def resolve(self, step: ActionStep) -> _Resolved:
        """Bind a step to its action's pre- and postconditions (cached by signature)."""
        key = step.signature
        found = self._resolved.get(key)
        if found is None:
            found = self._resolved[key] = self._resolve(step)
        return found

    def _resolve(self, step: ActionStep) -> _Resolved:
        stem = step.concept[:-2] if step.concept.endswith(".a") else step.concept
        action = self.catalogue.actions.get(stem)
        if action is None:
            return _Resolved(f"unknown_action: {step.concept}")
        if len(step.complements) != 1 or step.complements[0][0] not in action.complements:
            return _Resolved(
                f"invalid_complement: {stem} takes one of {', '.join(action.complements)}"
            )
        relation, target = step.complements[0]
        pre, post = action.conditions(relation)
        bindings = (
            ("?subject", step.subject or ""),
            ("?object", step.object or ""),
            ("?complement", target),
        )
        return _Resolved(None, pre, post, bindings)

    def check(self, step: ActionStep, state: State) -> str | None:
        """Why ``step`` cannot run in ``state`` (``None``: its preconditions hold)."""
        resolved = self.resolve(step)
        if resolved.reason is not None:
            return resolved.reason
        bindings = dict(resolved.bindings)
        for literal in resolved.pre:
            if not holds(literal, state, bindings):
                return f"precondition_failed: {literal}"
        return None

    def apply(self, step: ActionStep, state: State) -> State:
        """The state after ``step`` (call :meth:`check` first: preconditions are not tested)."""
        resolved = self.resolve(step)
        return apply(state, (), resolved.post, dict(resolved.bindings))

    def run(self, task: str | Template, steps: Sequence[ActionStep]) -> ExecutionResult:
        """Execute ``steps`` from the task's initial state (see :class:`SymbolicExecutor`).

        The outcome is a function of the task and the steps' signatures, so it is computed
        once and reused (with a fresh ``wall_time_s``).
        """
        start = time.perf_counter()
        key = (self.template(task).key, tuple(step.signature for step in steps))
        known = self._runs.get(key)
        if known is None:
            known = self._runs[key] = self._run(task, steps)
        return dataclasses.replace(known, wall_time_s=time.perf_counter() - start)

    def _run(self, task: str | Template, steps: Sequence[ActionStep]) -> ExecutionResult:
        state = self.initial_state(task)
        outcomes = []
        reason = None
        for index, step in enumerate(steps):
            reason = self.check(step, state)
            outcomes.append(StepOutcome(index, step.describe(), reason is None, reason))
            if reason is not None:
                break
            state = self.apply(step, state)
        missing = self.unmet_goal(task, state)
        if reason is None and missing:
            reason = f"goal_not_met: {', '.join(missing)}"
        return ExecutionResult(
            success=reason is None,
            failure_reason=reason,
            steps=tuple(outcomes),
            sim_time_s=0.0,
            wall_time_s=0.0,
            unmet_goal=missing,
            final_state=state,
        )


class SymbolicExecutor:
    """Execution by the knowledge's symbolic pre- and postconditions (the default backend).

    A step whose preconditions fail stops the execution with ``precondition_failed:
    <literal>``; after the last step the task type's goal must hold, else ``goal_not_met``.
    Deterministic: ``seed`` is accepted and ignored.

    Args:
        context: The environment's catalogue and knowledge base.
    """

    def __init__(self, context: ExecutorContext) -> None:
        self.model = SymbolicModel(context.catalogue)
        self._task: str | None = None
        self.state: State | None = None

    def execute(
        self, task: str, steps: Sequence[ActionStep], seed: int | None = None
    ) -> ExecutionResult:
        """Run ``steps`` from the task's initial state (see :meth:`Executor.execute`)."""
        result = self.model.run(task, steps)
        self._task, self.state = task, result.final_state
        return result

    def begin(self, task: str, seed: int | None = None) -> None:
        """Start a step-wise execution in the task's initial state."""
        self._task, self.state = task, self.model.initial_state(task)

    def step(self, step: ActionStep) -> StepOutcome:
        """Run one step; a failed step leaves the state as it was."""
        if self.state is None:
            raise RuntimeError("call begin(task) before step()")
        reason = self.model.check(step, self.state)
        if reason is None:
            self.state = self.model.apply(step, self.state)
        return StepOutcome(0, step.describe(), reason is None, reason)

    def render(self) -> np.ndarray | None:
        """``None``: the environment draws the symbolic state itself."""
        return None

    def close(self) -> None:
        """Nothing to release."""

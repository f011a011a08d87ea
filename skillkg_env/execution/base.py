"""What every execution backend implements: the :class:`Executor` protocol and its results.

An environment hands an executor the task and the action steps to run (a prior template
transferred to the task's objects, or one primitive at a time) and reads back an
:class:`ExecutionResult`. This module holds only the interface (the simulation imports it to
implement the physics backend); the backends and their registry are
:mod:`~skillkg_env.execution.symbolic` and :mod:`~skillkg_env.execution.registry`.

Failure reasons are short strings ``"<kind>: <detail>"``. Kinds common to every backend:
``unknown_action`` (the step's concept is no primitive), ``goal_not_met`` (every step ran, the
task's goal does not hold) and ``transfer_failed`` (set by the environment when a prior cannot
be transferred to the task; nothing was executed). Each backend adds its own: the symbolic one
``precondition_failed`` and ``invalid_complement``
(:class:`~skillkg_env.execution.symbolic.SymbolicExecutor`), the physics one the kinds of
:data:`skillkg_env.sim.motion.errors.REASONS` and ``invalid_step``
(:class:`skillkg_env.sim.executor.PhysicsExecutor`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from kg.makedrink.model import Catalogue
from kg.makedrink.predicates import State
from kg.store.base import ActionStep, KnowledgeBase


@dataclass(frozen=True)
class StepOutcome:
    """What happened to one step.

    Attributes:
        index: The step's position in the executed sequence (0-based).
        step: The step as :meth:`~kg.store.base.ActionStep.describe` writes it.
        success: Whether the step was carried out.
        failure_reason: Why not (see the module docstring), ``None`` on success.
        sim_time_s: Simulated time the step took, s (0 for symbolic execution).
    """

    index: int
    step: str
    success: bool
    failure_reason: str | None = None
    sim_time_s: float = 0.0

    def as_dict(self) -> dict[str, object]:
        """A plain-dict form (for ``info``)."""
        return {
            "index": self.index,
            "step": self.step,
            "success": self.success,
            "failure_reason": self.failure_reason,
            "sim_time_s": self.sim_time_s,
        }


@dataclass(frozen=True)
class CheckOutcome:
    """One condition of the task's goal, as a backend judged it.

    Attributes:
        name: The condition (the physics backend's: ``served``, ``mixed``, ``tidy``, ...).
        kind: ``measured`` (read from the simulated state) or ``rule`` (a declared rule
            standing for what is not simulated).
        passed: Whether it holds at the end.
    """

    name: str
    kind: str
    passed: bool

    def as_dict(self) -> dict[str, object]:
        """A plain-dict form (for ``info``)."""
        return {"name": self.name, "kind": self.kind, "passed": self.passed}


@dataclass(frozen=True)
class ExecutionResult:
    """The outcome of executing a sequence for a task.

    Attributes:
        success: Whether every step ran and the task's goal holds at the end.
        failure_reason: The first failure (see the module docstring), ``None`` on success.
        steps: One outcome per attempted step, in order; execution stops at the first failed
            step, so later steps have none.
        sim_time_s: Simulated time, s (0 for symbolic execution).
        wall_time_s: Wall-clock time the execution took, s (not deterministic: environments
            leave it out of ``info``).
        unmet_goal: The goal literals that do not hold at the end (ground).
        final_state: The symbolic state at the end, where the backend has one.
        checks: The goal's conditions as judged (the physics backend's, each ``measured`` or
            ``rule``; empty where a backend judges the goal as a whole).
    """

    success: bool
    failure_reason: str | None
    steps: tuple[StepOutcome, ...]
    sim_time_s: float
    wall_time_s: float
    unmet_goal: tuple[str, ...] = ()
    final_state: State | None = None
    checks: tuple[CheckOutcome, ...] = ()

    @property
    def success_measured(self) -> bool:
        """The outcome with the declared rules left out.

        Every step ran and every measured condition holds (``success`` where no condition is
        a rule).
        """
        if not any(c.kind == "rule" for c in self.checks):
            return self.success
        steps_ok = all(s.success for s in self.steps) and not self._stopped_early
        return steps_ok and all(c.passed for c in self.checks if c.kind == "measured")

    @property
    def _stopped_early(self) -> bool:
        return self.failure_reason is not None and not self.failure_reason.startswith(
            "goal_not_met"
        )

    @property
    def decided_by(self) -> tuple[str, ...]:
        """What decided the outcome.

        ``("step",)`` when a step failed (or nothing could be executed); else the kinds of the
        failed conditions (``measured``, ``rule``); on success the kinds of every condition
        judged; ``("goal",)`` for a backend that judges the goal as a whole.
        """
        if self._stopped_early:
            return ("step",)
        if not self.checks:
            return ("goal",)
        failed = {c.kind for c in self.checks if not c.passed}
        judged = failed if failed else {c.kind for c in self.checks}
        return tuple(sorted(judged))


@dataclass(frozen=True)
class ExecutorContext:
    """What a backend is built from.

    Attributes:
        catalogue: The make-drink knowledge (beverages, scene, primitives, task types).
        kb: The environment's knowledge base (``None`` where a caller runs a backend alone).
        render_mode: The environment's render mode (``None`` or ``"rgb_array"``).
    """

    catalogue: Catalogue
    kb: KnowledgeBase | None
    render_mode: str | None = None


@runtime_checkable
class Executor(Protocol):
    """The interface every execution backend implements."""

    def execute(
        self, task: str, steps: Sequence[ActionStep], seed: int | None = None
    ) -> ExecutionResult:
        """Run ``steps`` for ``task`` from the task's initial state.

        Args:
            task: The task's entity name, e.g. ``Pour_Coffee_e.t``.
            steps: The action steps, in order.
            seed: Seed of any randomness of the backend (noise, initial poses); the same
                seed must give the same result.

        Returns:
            The outcome.
        """
        ...

    def render(self) -> np.ndarray | None:
        """An RGB frame (``uint8 [H, W, 3]``) of the last state.

        ``None`` lets the environment draw its symbolic picture instead.
        """
        ...

    def close(self) -> None:
        """Release the backend's resources."""
        ...


@runtime_checkable
class StepwiseExecutor(Executor, Protocol):
    """A backend that also runs one step at a time (needed by the primitive-level env)."""

    def begin(self, task: str, seed: int | None = None) -> None:
        """Put the world in the task's initial state."""
        ...

    def step(self, step: ActionStep) -> StepOutcome:
        """Run one step from the current state."""
        ...


#: A backend's factory: a class taking the context is one.
ExecutorFactory = Callable[[ExecutorContext], Executor]

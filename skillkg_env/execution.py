"""Executing action sequences: the :class:`Executor` protocol, its registry, a symbolic backend.

An environment hands an executor the task and the action steps to run (a prior template
transferred to the task's objects, or one primitive at a time) and reads back an
:class:`ExecutionResult`. Two backends are named:

* ``"symbolic"`` (:class:`SymbolicExecutor`, the default): the knowledge's own pre- and
  postconditions of each primitive (:mod:`kg.makedrink.predicates`) run from the task's initial
  state (:func:`kg.makedrink.rules.initial_state`); the task type's goal must hold at the end.
  Deterministic and fast (no physics, ``sim_time_s`` is 0).
* ``"physics"``: the MuJoCo simulation. It is looked up lazily at
  :data:`PHYSICS_ENTRY_POINT` (``skillkg_env.sim.executor:PhysicsExecutor``), or wherever
  :func:`register_executor` points it, so the simulation plugs in without any change to the
  environment classes. Until it exists, asking for it raises :class:`ExecutionUnavailableError`.

A backend is a factory ``(ExecutorContext) -> Executor``: a class taking the context is one.

Failure reasons are short strings ``"<kind>: <detail>"``. The symbolic backend gives
``precondition_failed: <literal>`` (the literal as the knowledge states it, e.g.
``precondition_failed: affords(?object, pourable)``), ``unknown_action: <concept>``,
``invalid_complement: <action> takes one of <relations>``, ``goal_not_met: <literals>`` (ground,
e.g. ``goal_not_met: mixed(cup.o)``) and ``transfer_failed: <why>`` (set by the environment
when a prior cannot be transferred). A physics backend may add its own kinds (``ik_failed``,
``planning_failed``, ``object_dropped``, ...).

Example:
    >>> from kg.makedrink import build_make_drink_kb, load_catalogue
    >>> from kg.transfer import transfer
    >>> catalogue = load_catalogue()
    >>> kb = build_make_drink_kb(catalogue)
    >>> executor = make_executor("symbolic", ExecutorContext(catalogue, kb))
    >>> steps = transfer(kb, "Pour_Soda_a.t", "Pour_Coffee_e.t")
    >>> executor.execute("Pour_Coffee_e.t", steps).success
    True
"""

from __future__ import annotations

import dataclasses
import importlib
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from kg.makedrink.model import Catalogue, Template
from kg.makedrink.predicates import Literal, State, apply, holds, parse_literal, unmet
from kg.makedrink.rules import goal, initial_state
from kg.store.base import ActionStep, KnowledgeBase

#: Where the physics backend is looked up when nobody registered another.
PHYSICS_ENTRY_POINT = "skillkg_env.sim.executor:PhysicsExecutor"
#: The execution backends an environment accepts (``physics`` only once it exists).
EXECUTIONS: tuple[str, ...] = ("symbolic", "physics")


class ExecutionUnavailableError(RuntimeError):
    """An execution backend that is named but cannot be created (not written or not installed)."""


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
    """

    success: bool
    failure_reason: str | None
    steps: tuple[StepOutcome, ...]
    sim_time_s: float
    wall_time_s: float
    unmet_goal: tuple[str, ...] = ()
    final_state: State | None = None


@dataclass(frozen=True)
class ExecutorContext:
    """What a backend is built from.

    Attributes:
        catalogue: The make-drink knowledge (beverages, scene, primitives, task types).
        kb: The environment's knowledge base.
        render_mode: The environment's render mode (``None`` or ``"rgb_array"``).
    """

    catalogue: Catalogue
    kb: KnowledgeBase
    render_mode: str | None = None


@runtime_checkable
class Executor(Protocol):
    """The interface every execution backend implements (the physics one included)."""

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
        """Run one step from the current state; a failed step leaves the state unchanged."""
        ...


ExecutorFactory = Callable[[ExecutorContext], Executor]
_REGISTRY: dict[str, ExecutorFactory | str] = {
    "symbolic": "skillkg_env.execution:SymbolicExecutor",
    "physics": PHYSICS_ENTRY_POINT,
}


def register_executor(name: str, factory: ExecutorFactory | str) -> None:
    """Register (or replace) an execution backend.

    Args:
        name: The value of the environments' ``execution`` argument, e.g. ``"physics"``.
        factory: ``(ExecutorContext) -> Executor`` (a class taking the context), or its
            ``"module:attribute"`` path, imported when an environment first asks for it.

    Raises:
        ValueError: If ``name`` is not one of :data:`EXECUTIONS`.
    """
    if name not in EXECUTIONS:
        raise ValueError(f"unknown execution {name!r}; environments accept {', '.join(EXECUTIONS)}")
    _REGISTRY[name] = factory


def _unavailable(name: str, why: str) -> ExecutionUnavailableError:
    return ExecutionUnavailableError(
        f"execution={name!r} is not available yet: {why}. Use execution='symbolic' (the "
        f"default), or register a backend with skillkg_env.execution.register_executor("
        f"{name!r}, factory) or by defining {PHYSICS_ENTRY_POINT}"
    )


def resolve_factory(name: str) -> ExecutorFactory:
    """Return the factory registered for ``name``, importing it if it is a path.

    Raises:
        ValueError: If ``name`` is not one of :data:`EXECUTIONS`.
        ExecutionUnavailableError: If the backend's module or attribute does not exist.
    """
    if name not in _REGISTRY:
        raise ValueError(f"unknown execution {name!r}; environments accept {', '.join(EXECUTIONS)}")
    factory = _REGISTRY[name]
    if not isinstance(factory, str):
        return factory
    module_name, _, attribute = factory.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as error:
        if error.name is not None and module_name.startswith(error.name):
            raise _unavailable(
                name, f"no PhysicsExecutor is registered ({module_name} does not exist)"
            ) from None
        raise _unavailable(name, f"importing {module_name} failed: {error}") from error
    if not hasattr(module, attribute):
        raise _unavailable(name, f"{module_name} defines no {attribute!r}")
    return getattr(module, attribute)


def available(name: str) -> bool:
    """Whether the backend ``name`` can be created here."""
    try:
        resolve_factory(name)
    except (ExecutionUnavailableError, ValueError):
        return False
    return True


def make_executor(name: str, context: ExecutorContext) -> Executor:
    """Create the execution backend ``name`` for an environment.

    Raises:
        ValueError: If ``name`` is not one of :data:`EXECUTIONS`.
        ExecutionUnavailableError: If the backend does not exist yet (physics, for now).
        TypeError: If the factory returns something without the :class:`Executor` methods.
    """
    executor = resolve_factory(name)(context)
    if not isinstance(executor, Executor):
        raise TypeError(
            f"the {name!r} execution factory returned {type(executor).__name__}, which lacks "
            "execute(task, steps, seed), render() and close()"
        )
    return executor


# ------------------------------------------------------------------ symbolic execution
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

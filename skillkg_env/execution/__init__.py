"""Executing action sequences: the backend protocol, the symbolic backend, the registry.

* :mod:`~skillkg_env.execution.base`: the :class:`Executor` and :class:`StepwiseExecutor`
  protocols and their results (:class:`ExecutionResult`, :class:`StepOutcome`,
  :class:`CheckOutcome`); the
  simulation implements them.
* :mod:`~skillkg_env.execution.symbolic`: :class:`SymbolicExecutor`, the default backend.
* :mod:`~skillkg_env.execution.registry`: backends by name (``symbolic``, ``physics``),
  :func:`make_executor`, :func:`register_executor`.

Nothing here imports the simulation: mujoco is loaded when an environment asks for physics.
"""

from skillkg_env.execution.base import (
    CheckOutcome,
    ExecutionResult,
    Executor,
    ExecutorContext,
    ExecutorFactory,
    StepOutcome,
    StepwiseExecutor,
)
from skillkg_env.execution.registry import (
    EXECUTIONS,
    ExecutionUnavailableError,
    available,
    make_executor,
    physics_executor,
    register_executor,
    resolve_factory,
)
from skillkg_env.execution.symbolic import SymbolicExecutor, SymbolicModel

__all__ = [
    "EXECUTIONS",
    "CheckOutcome",
    "ExecutionResult",
    "ExecutionUnavailableError",
    "Executor",
    "ExecutorContext",
    "ExecutorFactory",
    "StepOutcome",
    "StepwiseExecutor",
    "SymbolicExecutor",
    "SymbolicModel",
    "available",
    "make_executor",
    "physics_executor",
    "register_executor",
    "resolve_factory",
]

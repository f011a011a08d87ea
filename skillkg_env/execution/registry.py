"""The execution backends by name: ``symbolic`` and ``physics``, and how to replace them.

An environment's ``execution`` argument names a backend; :func:`make_executor` builds it from
the registered factory ``(ExecutorContext) -> Executor``. Each registration also declares the
modules the backend needs, checked (without importing them) before the factory runs, so a
missing dependency is a clear :class:`ExecutionUnavailableError` naming it.

* ``"symbolic"``: :class:`~skillkg_env.execution.symbolic.SymbolicExecutor`, needs nothing.
* ``"physics"``: :func:`physics_executor`, the MuJoCo simulation
  (:class:`skillkg_env.sim.executor.PhysicsExecutor`). It imports the simulation, and with it
  mujoco, only when an environment asks for physics.

:func:`register_executor` replaces a backend (tests plug a stand-in into ``physics``).
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass

from skillkg_env.execution.base import Executor, ExecutorContext, ExecutorFactory
from skillkg_env.execution.symbolic import SymbolicExecutor

#: The execution backends an environment accepts.
EXECUTIONS: tuple[str, ...] = ("symbolic", "physics")
#: The modules the physics backend imports (all installed with the package).
PHYSICS_REQUIRES: tuple[str, ...] = ("mujoco", "dm_control", "ompl")


class ExecutionUnavailableError(RuntimeError):
    """A backend whose dependencies are not installed here."""


def physics_executor(context: ExecutorContext) -> Executor:
    """The MuJoCo backend (``execution="physics"``); imports the simulation on first use."""
    from skillkg_env.sim.executor import PhysicsExecutor

    return PhysicsExecutor(context)


@dataclass(frozen=True)
class Backend:
    """A registered backend.

    Attributes:
        factory: Builds the executor from an environment's context.
        requires: Top-level modules the factory imports, checked before it runs.
    """

    factory: ExecutorFactory
    requires: tuple[str, ...] = ()

    def missing(self) -> tuple[str, ...]:
        """The required modules that are not installed."""
        return tuple(m for m in self.requires if importlib.util.find_spec(m) is None)


_DEFAULTS: dict[str, Backend] = {
    "symbolic": Backend(SymbolicExecutor),
    "physics": Backend(physics_executor, PHYSICS_REQUIRES),
}
_REGISTRY: dict[str, Backend] = dict(_DEFAULTS)


def _known(name: str) -> None:
    if name not in EXECUTIONS:
        raise ValueError(f"unknown execution {name!r}; environments accept {', '.join(EXECUTIONS)}")


def register_executor(
    name: str, factory: ExecutorFactory | None = None, requires: tuple[str, ...] = ()
) -> None:
    """Register (or replace) an execution backend.

    Args:
        name: The value of the environments' ``execution`` argument, e.g. ``"physics"``.
        factory: ``(ExecutorContext) -> Executor`` (a class taking the context is one);
            ``None`` restores the package's own backend.
        requires: Modules the factory needs (checked, not imported, before it runs).

    Raises:
        ValueError: If ``name`` is not one of :data:`EXECUTIONS`.
    """
    _known(name)
    _REGISTRY[name] = _DEFAULTS[name] if factory is None else Backend(factory, tuple(requires))


def resolve_factory(name: str) -> ExecutorFactory:
    """The factory registered for ``name``, once its dependencies are found.

    Raises:
        ValueError: If ``name`` is not one of :data:`EXECUTIONS`.
        ExecutionUnavailableError: If a module the backend needs is not installed.
    """
    _known(name)
    backend = _REGISTRY[name]
    missing = backend.missing()
    if missing:
        raise ExecutionUnavailableError(
            f"execution={name!r} needs {', '.join(missing)}, which is not installed here; "
            "reinstall the package with its dependencies (pip install skillkg-gym), or use "
            "execution='symbolic'"
        )
    return backend.factory


def available(name: str) -> bool:
    """Whether the backend ``name`` can be created here (nothing is imported to tell)."""
    try:
        resolve_factory(name)
    except (ExecutionUnavailableError, ValueError):
        return False
    return True


def make_executor(name: str, context: ExecutorContext) -> Executor:
    """Create the execution backend ``name`` for an environment.

    Raises:
        ValueError: If ``name`` is not one of :data:`EXECUTIONS`.
        ExecutionUnavailableError: If a module the backend needs is not installed.
        TypeError: If the factory returns something without the :class:`Executor` methods.
    """
    executor = resolve_factory(name)(context)
    if not isinstance(executor, Executor):
        raise TypeError(
            f"the {name!r} execution factory returned {type(executor).__name__}, which lacks "
            "execute(task, steps, seed), render() and close()"
        )
    return executor

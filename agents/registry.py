"""The agent registry: name -> factory of a template-selection agent.

Besides the registered names, :func:`make_agent` accepts an import path
``"package.module:ClassName"`` (as Gymnasium's entry points), so an agent written outside this
project plugs into the benchmarks without being registered: the class must subclass
:class:`agents.base.Agent` or at least provide ``fit(kb)`` and ``choose(kb, task, priors)``.

Example:
    >>> sorted(AGENTS)[:3]
    ['distmult', 'handling', 'line-bfs']
    >>> make_agent("transe").name
    'transe'
    >>> make_agent("agents.pattern:PatternMatchingAgent").name
    'pattern'
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable
from functools import partial

from agents.base import Agent
from agents.embedding import EmbeddingAgent
from agents.handling import HandlingAgent
from agents.pattern import PatternMatchingAgent

__all__ = ["AGENTS", "load_agent_class", "make_agent"]

#: Agent name -> factory (keyword arguments go to the agent's constructor).
AGENTS: dict[str, Callable[..., Agent]] = {
    "pattern": PatternMatchingAgent,
    "transe": partial(EmbeddingAgent, "transe"),
    "distmult": partial(EmbeddingAgent, "distmult"),
    "line-bfs": partial(EmbeddingAgent, "line-bfs"),
    "rgcn": partial(EmbeddingAgent, "rgcn"),
    "handling": HandlingAgent,
}

#: Methods an external agent class must provide when it does not subclass :class:`Agent`.
REQUIRED_METHODS: tuple[str, ...] = ("fit", "choose")


def load_agent_class(path: str) -> type:
    """Import the agent class named by ``"package.module:ClassName"``.

    Raises:
        ValueError: If the path is malformed, the module cannot be imported, it has no such
            attribute, or the attribute is not a class with ``fit`` and ``choose``.
    """
    module_name, _, class_name = path.partition(":")
    if not module_name or not class_name or ":" in class_name:
        raise ValueError(f"agent {path!r}: an external agent is named 'package.module:ClassName'")
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise ValueError(
            f"agent {path!r}: cannot import module {module_name!r} ({error}); "
            "is its package installed or on PYTHONPATH?"
        ) from error
    try:
        cls = getattr(module, class_name)
    except AttributeError:
        raise ValueError(
            f"agent {path!r}: module {module_name!r} has no attribute {class_name!r}"
        ) from None
    if not inspect.isclass(cls):
        raise ValueError(f"agent {path!r}: {class_name!r} is a {type(cls).__name__}, not a class")
    if not issubclass(cls, Agent):
        missing = [m for m in REQUIRED_METHODS if not callable(getattr(cls, m, None))]
        if missing:
            raise ValueError(
                f"agent {path!r}: class {class_name!r} is not an agents.base.Agent subclass "
                f"and has no {' or '.join(missing)} method"
            )
    return cls


def make_agent(name: str, **kwargs: object) -> Agent:
    """Create the agent registered under ``name``, or the class ``"package.module:Class"``.

    Args:
        name: A registered name (see :data:`AGENTS`) or an import path of an agent class.
        **kwargs: Constructor arguments (the benchmarks pass ``seed``).

    Raises:
        ValueError: If no agent has that name (the message lists the known ones), or the
            import path does not name a usable agent class or the class does not accept
            ``kwargs``.
    """
    if ":" in name:
        cls = load_agent_class(name)
        try:
            inspect.signature(cls).bind(**kwargs)
        except TypeError as error:
            raise ValueError(
                f"agent {name!r}: the constructor does not accept {sorted(kwargs)} ({error})"
            ) from None
        except ValueError:  # no signature to inspect (a builtin): let the call decide
            pass
        return cls(**kwargs)
    try:
        factory = AGENTS[name]
    except KeyError:
        raise ValueError(
            f"unknown agent {name!r}; known agents: {', '.join(sorted(AGENTS))}, "
            "or an agent class as 'package.module:ClassName'"
        ) from None
    return factory(**kwargs)

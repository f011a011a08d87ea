"""The agent registry: name -> factory of a template-selection agent.

Example:
    >>> sorted(AGENTS)[:3]
    ['distmult', 'line-bfs', 'pattern']
    >>> make_agent("transe").name
    'transe'
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial

from agents.base import Agent
from agents.embedding import EmbeddingAgent
from agents.pattern import PatternMatchingAgent

__all__ = ["AGENTS", "make_agent"]

#: Agent name -> factory (keyword arguments go to the agent's constructor).
AGENTS: dict[str, Callable[..., Agent]] = {
    "pattern": PatternMatchingAgent,
    "transe": partial(EmbeddingAgent, "transe"),
    "distmult": partial(EmbeddingAgent, "distmult"),
    "line-bfs": partial(EmbeddingAgent, "line-bfs"),
    "rgcn": partial(EmbeddingAgent, "rgcn"),
}


def make_agent(name: str, **kwargs: object) -> Agent:
    """Create the agent registered under ``name``.

    Raises:
        ValueError: If no agent has that name (the message lists the known ones).
    """
    try:
        factory = AGENTS[name]
    except KeyError:
        raise ValueError(
            f"unknown agent {name!r}; known agents: {', '.join(sorted(AGENTS))}"
        ) from None
    return factory(**kwargs)

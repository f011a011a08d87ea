"""Knowledge-base stores: one interface (:class:`KnowledgeBase`), several backends."""

from kg.store.base import (
    ActionStep,
    Entity,
    InstanceRecord,
    KBStats,
    KnowledgeBase,
    Subgraph,
    Triple,
    signatures,
)
from kg.store.memory import MemoryStore

__all__ = [
    "ActionStep",
    "Entity",
    "InstanceRecord",
    "KBStats",
    "KnowledgeBase",
    "MemoryStore",
    "Subgraph",
    "Triple",
    "signatures",
]

"""Knowledge-base stores: one interface (:class:`KnowledgeBase`), several backends.

Open any of them from an address with :func:`open` (``kg.store.open("sqlite:///kb.sqlite")``,
``kg.store.open("bolt://127.0.0.1:7687?namespace=NS")``; see :mod:`kg.store.address`).
"""

from kg.store.address import AddressError, StoreAddress, parse_address
from kg.store.address import open_store as open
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
    "AddressError",
    "Entity",
    "InstanceRecord",
    "KBStats",
    "KnowledgeBase",
    "MemoryStore",
    "StoreAddress",
    "Subgraph",
    "Triple",
    "open",
    "parse_address",
    "signatures",
]

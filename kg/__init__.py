"""Knowledge graph: schema, datasets, stores, queries and updates.

``kg`` knows nothing of ``skillkg_env`` or ``agents``: data flows one way, from here up.
"""

from kg.errors import DataFormatError, DataNotFoundError, KGError, SchemaError, StoreError
from kg.schema import KnowledgeType, Layer

__all__ = [
    "DataFormatError",
    "DataNotFoundError",
    "KGError",
    "KnowledgeType",
    "Layer",
    "SchemaError",
    "StoreError",
]

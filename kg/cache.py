"""The project's cache folder: downloads, the Neo4j test server, its connection file.

``$SKILLKG_CACHE`` when set, else ``~/.cache/skillkg-gym``. The data fetcher
(:mod:`kg.datasets.fetch`), the Neo4j test server (:mod:`kg.neo4j_server`) and the Neo4j
store's settings (:mod:`kg.store.neo4j_settings`) all find it here.
"""

from __future__ import annotations

import os
from pathlib import Path

#: Environment variable naming the cache folder.
CACHE_ENV = "SKILLKG_CACHE"


def cache_root() -> Path:
    """Return ``$SKILLKG_CACHE``, else ``~/.cache/skillkg-gym`` (not created here)."""
    env = os.environ.get(CACHE_ENV)
    return Path(env).expanduser() if env else Path.home() / ".cache" / "skillkg-gym"

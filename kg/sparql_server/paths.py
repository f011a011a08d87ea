"""Where the SPARQL development server keeps its files.

Everything lives under ``<cache>/sparql/``, where ``<cache>`` is the ``cache_dir`` argument,
else ``$SKILLKG_CACHE``, else ``~/.cache/skillkg-gym``::

    sparql/
      server.json      state of the running server (pid, port, endpoint URL, store, digest)
      server.log       stdout and stderr of the Oxigraph server
      store-<digest>/  the Oxigraph store built from the source files with that digest
      .lock            serialises start, stop and builds between processes
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from kg.neo4j_server.paths import default_cache_root

#: Environment variable a client reads for the endpoint URL (``skillkg kb fuse``, the tests).
ENV_ENDPOINT = "SKILLKG_SPARQL_ENDPOINT"
#: The Oxigraph server's own default port.
DEFAULT_PORT = 7878
DEFAULT_HOST = "127.0.0.1"
#: Text in the server's command line that marks a process as ours.
SERVER_MARKER = "serve-read-only"


@dataclass(frozen=True)
class ServerPaths:
    """The files and folders of one SPARQL development server.

    Args:
        root: The ``sparql/`` directory holding everything else.
    """

    root: Path

    @classmethod
    def for_cache(cls, cache_dir: str | os.PathLike[str] | None = None) -> ServerPaths:
        """Returns the paths under ``<cache_dir>/sparql`` (default cache root if ``None``)."""
        base = Path(cache_dir).expanduser() if cache_dir is not None else default_cache_root()
        return cls(base.resolve() / "sparql")

    @property
    def state_file(self) -> Path:
        """JSON state of the running server."""
        return self.root / "server.json"

    @property
    def log_file(self) -> Path:
        """The server's stdout and stderr."""
        return self.root / "server.log"

    @property
    def lock_file(self) -> Path:
        """Serialises start, stop and builds."""
        return self.root / ".lock"

    def store(self, digest: str) -> Path:
        """The Oxigraph store built from sources with ``digest``."""
        return self.root / f"store-{digest}"

"""Where the Neo4j development server keeps its files, and the names of its settings.

Everything lives under one directory, ``<cache>/neo4j/``, where ``<cache>`` is the ``cache_dir``
argument, else ``$SKILLKG_CACHE``, else ``~/.cache/skillkg-gym``::

    neo4j/
      server.json      state of the running server (pid, uri, user, password; mode 0600)
      connection.json  where clients connect (uri, user, password_file), read by the Neo4j
                       store's settings (kg.store.neo4j_settings); present while it runs
      server.log       stdout and stderr of the launcher
      password         the generated password, kept with the data it protects (mode 0600)
      home/            the Neo4j home: data/ (the store) and logs/ (debug.log, ...)
      launcher/        the built launcher: the jar, lib/ and build.json (the source hash)
      build.log        output of the last Maven build
      maven-repo/      Maven's local repository (unless $SKILLKG_MAVEN_REPO names another)
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from kg.cache import CACHE_ENV, cache_root
from kg.store.neo4j_settings import CONNECTION_FILE_NAME
from kg.store.neo4j_settings import ENV_PASSWORD as ENV_PASSWORD
from kg.store.neo4j_settings import ENV_URI as ENV_URI
from kg.store.neo4j_settings import ENV_USER as ENV_USER

#: Environment variables read by this package (the store's settings define the connection ones).
ENV_CACHE = CACHE_ENV
ENV_MAVEN_REPO = "SKILLKG_MAVEN_REPO"
ENV_HEAP = "SKILLKG_NEO4J_HEAP"
#: Environment variable through which the launcher receives the password (not argv: ``ps``).
ENV_LAUNCHER_PASSWORD = "SKILLKG_NEO4J_LAUNCHER_PASSWORD"

DEFAULT_PORT = 7687
DEFAULT_USER = "neo4j"
DEFAULT_HOST = "127.0.0.1"
#: Neo4j's own minimum (``dbms.security.auth_minimum_password_length``).
MIN_PASSWORD_LENGTH = 8

#: Text in the launcher's command line that marks a process as ours (the jar's file name).
LAUNCHER_MARKER = "skillkg-neo4j-launcher"
#: The launcher's Maven project, shipped inside the package.
LAUNCHER_SOURCE = Path(__file__).resolve().parent / "launcher"


def default_cache_root() -> Path:
    """Returns ``$SKILLKG_CACHE``, else ``~/.cache/skillkg-gym``."""
    return cache_root()


@dataclass(frozen=True)
class ServerPaths:
    """The files and folders of one Neo4j development server.

    Args:
        root: The ``neo4j/`` directory holding everything else.
    """

    root: Path

    @classmethod
    def for_cache(cls, cache_dir: str | os.PathLike[str] | None = None) -> ServerPaths:
        """Returns the paths under ``<cache_dir>/neo4j`` (default cache root if ``None``)."""
        base = Path(cache_dir).expanduser() if cache_dir is not None else default_cache_root()
        return cls(base.resolve() / "neo4j")

    @property
    def state_file(self) -> Path:
        """JSON state of the running server."""
        return self.root / "server.json"

    @property
    def connection_file(self) -> Path:
        """Where clients find the running server (see :mod:`kg.store.neo4j_settings`)."""
        return self.root / CONNECTION_FILE_NAME

    @property
    def log_file(self) -> Path:
        """The launcher's stdout and stderr."""
        return self.root / "server.log"

    @property
    def password_file(self) -> Path:
        """The generated password of the store under :attr:`home`."""
        return self.root / "password"

    @property
    def lock_file(self) -> Path:
        """Serialises start, stop and builds between processes."""
        return self.root / ".lock"

    @property
    def home(self) -> Path:
        """The Neo4j home (``data/``, ``logs/``)."""
        return self.root / "home"

    @property
    def build_dir(self) -> Path:
        """Maven's build directory for the launcher."""
        return self.root / "launcher"

    @property
    def build_log(self) -> Path:
        """Output of the last Maven build."""
        return self.root / "build.log"

    @property
    def maven_repo(self) -> Path:
        """Maven's local repository: ``$SKILLKG_MAVEN_REPO``, else ``maven-repo/`` here."""
        env = os.environ.get(ENV_MAVEN_REPO)
        return Path(env).expanduser().resolve() if env else self.root / "maven-repo"

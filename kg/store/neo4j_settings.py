"""Settings of the Neo4j store: where to connect, as whom, and how long to wait.

Each setting is taken from the first of these that gives it:

1. the argument (``Neo4jStore(uri=..., password=...)``, ``skillkg kb ... --uri``);
2. the environment: ``SKILLKG_NEO4J_URI``, ``SKILLKG_NEO4J_USER``, ``SKILLKG_NEO4J_PASSWORD``,
   ``SKILLKG_NEO4J_DATABASE``, ``SKILLKG_NEO4J_CONNECT_TIMEOUT`` (seconds);
3. the **connection file** ``<cache>/neo4j/connection.json`` (``<cache>`` is
   ``$SKILLKG_CACHE`` or ``~/.cache/skillkg-gym``), which the test server
   (``skillkg kb neo4j start``) writes when it is ready and removes when it stops:
   ``{"uri": ..., "user": ..., "password_file": ...}``, the password itself staying in its
   mode-0600 ``password_file``. The file's user and password are used only for the file's URI;
   a URI given by argument or environment never receives them;
4. the defaults: ``bolt://127.0.0.1:7687``, user ``neo4j``, the server's home database, 5 s.

The password has no default: without one, :func:`load_settings` raises
:class:`Neo4jSettingsError` saying where to set it. This module reads files only; it knows
nothing of the server package (which writes the connection file through
:func:`write_connection_file`).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlsplit

from kg.cache import cache_root
from kg.errors import StoreError
from kg.store.address import NEO4J_SCHEMES

ENV_URI = "SKILLKG_NEO4J_URI"
ENV_USER = "SKILLKG_NEO4J_USER"
ENV_PASSWORD = "SKILLKG_NEO4J_PASSWORD"
ENV_DATABASE = "SKILLKG_NEO4J_DATABASE"
ENV_CONNECT_TIMEOUT = "SKILLKG_NEO4J_CONNECT_TIMEOUT"

DEFAULT_URI = "bolt://127.0.0.1:7687"
DEFAULT_USER = "neo4j"
#: Seconds to wait for a server to answer before giving up.
DEFAULT_CONNECT_TIMEOUT_S = 5.0
#: Name of the connection file inside ``<cache>/neo4j/``.
CONNECTION_FILE_NAME = "connection.json"


class Neo4jSettingsError(StoreError):
    """A Neo4j setting is missing or malformed (the message says where to set it)."""


@dataclass(frozen=True)
class Neo4jSettings:
    """Where and as whom the Neo4j store connects.

    Attributes:
        uri: Bolt URI, e.g. ``bolt://127.0.0.1:7687``.
        user: User name.
        password: Password (not shown in ``repr``); ``None`` only from
            ``load_settings(require_password=False)``.
        database: Database name; ``None``: the server's home database.
        connect_timeout_s: Seconds to wait for the server.
        source: Where the URI came from (``argument``, the variable, the connection file or
            ``default``), named in errors.
    """

    uri: str
    user: str
    password: str | None = field(repr=False)
    database: str | None = None
    connect_timeout_s: float = DEFAULT_CONNECT_TIMEOUT_S
    source: str = "default"

    @property
    def auth(self) -> tuple[str, str]:
        """``(user, password)`` for ``GraphDatabase.driver(uri, auth=...)``."""
        return (self.user, self.password or "")


def connection_file(cache_dir: str | os.PathLike[str] | None = None) -> Path:
    """The connection file of the test server of a cache folder (default: the cache root)."""
    base = Path(cache_dir).expanduser() if cache_dir is not None else cache_root()
    return base.resolve() / "neo4j" / CONNECTION_FILE_NAME


def write_connection_file(path: Path, uri: str, user: str, password_file: Path) -> None:
    """Write a connection file atomically (what the test server does when it is ready)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps({"uri": uri, "user": user, "password_file": str(password_file)}, indent=2)
    staging = path.with_name(f".{path.name}.{os.getpid()}")
    staging.write_text(text + "\n", encoding="utf-8")
    os.replace(staging, path)


def read_connection_file(path: Path) -> tuple[str, str, str | None] | None:
    """Read a connection file: ``(uri, user, password)``, or ``None`` if there is none.

    The password is ``None`` when its file is gone (a server stopped uncleanly).

    Raises:
        Neo4jSettingsError: If the file exists but is not a connection file.
    """
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        uri, user, password_file = data["uri"], data["user"], Path(data["password_file"])
    except FileNotFoundError:
        return None
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise Neo4jSettingsError(
            f"{path} is not a Neo4j connection file ({error}); delete it, or restart the test "
            "server with `skillkg kb neo4j start`"
        ) from None
    try:
        password = password_file.read_text(encoding="utf-8").strip() or None
    except OSError:
        password = None
    return str(uri), str(user), password


def load_settings(
    uri: str | None = None,
    user: str | None = None,
    password: str | None = None,
    database: str | None = None,
    connect_timeout_s: float | None = None,
    *,
    cache_dir: str | os.PathLike[str] | None = None,
    require_password: bool = True,
) -> Neo4jSettings:
    """Fill in the settings not given from the environment, the connection file, the defaults.

    Args:
        uri: Bolt URI.
        user: User name.
        password: Password.
        database: Database name.
        connect_timeout_s: Seconds to wait for the server.
        cache_dir: The cache folder whose connection file is read (default: the cache root).
        require_password: Raise when no password is found (else ``password=None``).

    Returns:
        The settings.

    Raises:
        Neo4jSettingsError: If no password is found (and one is required), or the timeout or
            connection file is malformed.
    """
    env = os.environ
    path = connection_file(cache_dir)
    found = read_connection_file(path)
    if uri:
        source = "argument"
    elif env.get(ENV_URI):
        uri, source = env[ENV_URI], ENV_URI
    elif found is not None:
        uri, source = found[0], f"connection file {path}"
    else:
        uri, source = DEFAULT_URI, "default"
    scheme = urlsplit(uri).scheme.lower()
    if scheme not in NEO4J_SCHEMES:
        raise Neo4jSettingsError(
            f"the Neo4j URI {uri!r} (from {source}) has scheme {scheme or 'none'!r}; the store "
            f"speaks Bolt: use one of {', '.join(s + '://' for s in NEO4J_SCHEMES)}, "
            "e.g. bolt://127.0.0.1:7687"
        )
    from_file = found is not None and found[0] == uri
    user = user or env.get(ENV_USER) or (found[1] if from_file else None) or DEFAULT_USER
    if password is None:
        password = env.get(ENV_PASSWORD) or (found[2] if from_file else None)
    if password is None and require_password:
        raise Neo4jSettingsError(
            f"no password for the Neo4j server at {uri} (URI from {source}): pass --password "
            f"(password=...), set {ENV_PASSWORD}, or start the test server with "
            f"`skillkg kb neo4j start`, which writes its connection file {path}"
        )
    return Neo4jSettings(
        uri=uri,
        user=user,
        password=password,
        database=database or env.get(ENV_DATABASE) or None,
        connect_timeout_s=_timeout(connect_timeout_s, env.get(ENV_CONNECT_TIMEOUT)),
        source=source,
    )


def _timeout(given: float | None, text: str | None) -> float:
    if given is None and text:
        try:
            given = float(text)
        except ValueError:
            raise Neo4jSettingsError(
                f"{ENV_CONNECT_TIMEOUT}={text!r} is not a number of seconds"
            ) from None
    if given is None:
        return DEFAULT_CONNECT_TIMEOUT_S
    if isinstance(given, bool) or not math.isfinite(given) or given <= 0:
        raise Neo4jSettingsError(f"the connect timeout must be a positive number, got {given!r}")
    return float(given)

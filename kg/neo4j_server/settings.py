"""Connection settings for a Neo4j server: from the environment, else the running dev server."""

from __future__ import annotations

import os
import shlex
from dataclasses import dataclass, field
from typing import Literal

from kg.neo4j_server.paths import (
    DEFAULT_HOST,
    DEFAULT_PORT,
    DEFAULT_USER,
    ENV_PASSWORD,
    ENV_URI,
    ENV_USER,
    ServerPaths,
)
from kg.neo4j_server.state import read_state

Source = Literal["env", "state", "default"]


@dataclass(frozen=True)
class ConnectionSettings:
    """Where and as whom to connect to Neo4j.

    Args:
        uri: Bolt URI.
        user: User name.
        password: Password (not shown in ``repr``); ``None`` if none is known.
        source: Where they came from: ``env`` (``SKILLKG_NEO4J_URI`` is set), ``state`` (the
            state file of the dev server) or ``default`` (neither: the default address).
    """

    uri: str
    user: str
    password: str | None = field(repr=False)
    source: Source

    @property
    def auth(self) -> tuple[str, str]:
        """``(user, password)`` for ``GraphDatabase.driver(uri, auth=...)``."""
        return (self.user, self.password or "")

    def export_lines(self) -> list[str]:
        """Shell ``export`` lines for the three ``SKILLKG_NEO4J_*`` variables."""
        values = {ENV_URI: self.uri, ENV_USER: self.user, ENV_PASSWORD: self.password or ""}
        return [f"export {name}={shlex.quote(value)}" for name, value in values.items()]


def connection_settings(cache_dir: str | os.PathLike[str] | None = None) -> ConnectionSettings:
    """Returns the settings to connect to Neo4j with.

    If ``SKILLKG_NEO4J_URI`` is set, all three come from the environment
    (``SKILLKG_NEO4J_USER`` defaulting to ``neo4j``, ``SKILLKG_NEO4J_PASSWORD``). Otherwise
    they come from the state file of the dev server started from ``cache_dir``, and if there is
    none, the default address ``bolt://127.0.0.1:7687`` with the user and password from the
    environment. Nothing is checked here: see :func:`kg.neo4j_server.bolt.check_bolt`.

    Args:
        cache_dir: Cache root of the dev server (default ``$SKILLKG_CACHE`` or
            ``~/.cache/skillkg-gym``).
    """
    env_user = os.environ.get(ENV_USER) or DEFAULT_USER
    env_password = os.environ.get(ENV_PASSWORD) or None
    uri = os.environ.get(ENV_URI)
    if uri:
        return ConnectionSettings(uri, env_user, env_password, "env")
    info = read_state(ServerPaths.for_cache(cache_dir).state_file)
    if info is not None:
        return ConnectionSettings(info.uri, info.user, info.password, "state")
    return ConnectionSettings(
        f"bolt://{DEFAULT_HOST}:{DEFAULT_PORT}", env_user, env_password, "default"
    )

"""Connection settings for the tests and tools that use the test server.

The Neo4j store reads its settings itself (:mod:`kg.store.neo4j_settings`: arguments, the
``SKILLKG_NEO4J_*`` variables, the connection file this server writes). This module adds what
only the server package knows: the state file of a running server, for a server started before
connection files existed, and the shell lines that point a terminal at it.
"""

from __future__ import annotations

import os
import shlex
from dataclasses import replace
from pathlib import Path

from kg.neo4j_server.paths import ENV_PASSWORD, ENV_URI, ENV_USER, ServerPaths
from kg.neo4j_server.state import read_state
from kg.store.neo4j_settings import Neo4jSettings, load_settings

#: The settings type (one for the store and the server).
ConnectionSettings = Neo4jSettings


def connection_settings(cache_dir: str | os.PathLike[str] | None = None) -> ConnectionSettings:
    """Returns the settings to connect to Neo4j with (nothing is checked here).

    Those of :func:`kg.store.neo4j_settings.load_settings` (without requiring a password); when
    they name no password, the state file of a server started from ``cache_dir`` fills in its
    URI, user and password (if no URI was given, or the same one).

    Args:
        cache_dir: Cache root of the test server (default ``$SKILLKG_CACHE`` or
            ``~/.cache/skillkg-gym``).
    """
    settings = load_settings(cache_dir=cache_dir, require_password=False)
    if settings.password is not None:
        return settings
    info = read_state(ServerPaths.for_cache(cache_dir).state_file)
    if info is not None and (settings.source == "default" or info.uri == settings.uri):
        user = settings.user if os.environ.get(ENV_USER) else info.user
        return replace(settings, uri=info.uri, user=user, password=info.password, source="state")
    return settings


def export_lines(uri: str, user: str, password_file: Path) -> list[str]:
    """Shell ``export`` lines for the three ``SKILLKG_NEO4J_*`` variables.

    The password is not written out: the line reads it from ``password_file`` when the shell
    runs it, so that it never appears on a terminal or in a log.
    """
    quoted = shlex.quote(str(password_file))
    return [
        f"export {ENV_URI}={shlex.quote(uri)}",
        f"export {ENV_USER}={shlex.quote(user)}",
        f'export {ENV_PASSWORD}="$(cat {quoted})"',
    ]

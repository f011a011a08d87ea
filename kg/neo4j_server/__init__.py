"""A Neo4j server for development and tests: Neo4j 5.26 community, embedded, Bolt on loopback.

:func:`start` builds a small Java launcher (Maven; cached) and starts it detached with
authentication on ``bolt://127.0.0.1:<port>`` (``LOAD CSV`` from file URLs off), then writes the
connection file the Neo4j store reads (:mod:`kg.store.neo4j_settings`); :func:`stop` ends it
and removes that file; :func:`status` checks it; :func:`connection_settings` tells tests and
tools where to connect (the store's settings, else the running server's state file). The store
never imports this package. The command line is :data:`kg.neo4j_server.cli.neo4j_app`
(``skillkg kb neo4j``, or ``python -m kg.neo4j_server``).
"""

from kg.neo4j_server.bolt import check_bolt
from kg.neo4j_server.errors import (
    AlreadyRunningError,
    BoltAuthError,
    BoltUnavailableError,
    Neo4jServerError,
)
from kg.neo4j_server.server import start, status, stop
from kg.neo4j_server.settings import ConnectionSettings, connection_settings
from kg.neo4j_server.state import ServerInfo

__all__ = [
    "AlreadyRunningError",
    "BoltAuthError",
    "BoltUnavailableError",
    "ConnectionSettings",
    "Neo4jServerError",
    "ServerInfo",
    "check_bolt",
    "connection_settings",
    "start",
    "status",
    "stop",
]

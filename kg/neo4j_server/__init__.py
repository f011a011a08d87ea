"""A Neo4j server for development and tests: Neo4j 5.26 community, embedded, Bolt on loopback.

:func:`start` builds a small Java launcher (Maven; cached) and starts it detached with
authentication on ``bolt://127.0.0.1:<port>``; :func:`stop` ends it; :func:`status` checks it;
:func:`connection_settings` tells code and tests where to connect (``SKILLKG_NEO4J_*`` variables,
else the running server). The command line is :data:`kg.neo4j_server.cli.neo4j_app`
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

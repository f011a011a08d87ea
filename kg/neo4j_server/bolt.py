"""Checks that a Neo4j server answers Bolt with given credentials."""

from __future__ import annotations

import logging
import socket

from neo4j import GraphDatabase
from neo4j.exceptions import AuthError, DriverError, Neo4jError, ServiceUnavailable

from kg.neo4j_server.errors import BoltAuthError, BoltUnavailableError


def check_bolt(uri: str, user: str, password: str | None, timeout_s: float = 5.0) -> None:
    """Connects to ``uri`` with the official driver and verifies the credentials.

    Args:
        uri: A Bolt URI (``bolt://host:port`` or ``neo4j://host:port``).
        user: User name.
        password: Password (``None``: an empty one, which a server with auth refuses).
        timeout_s: Connection timeout in seconds.

    Raises:
        BoltAuthError: The server answers but refuses the credentials.
        BoltUnavailableError: No Bolt server answers at ``uri``.
    """
    # The driver logs each failed attempt as a warning; the caller reports failures itself.
    driver_log = logging.getLogger("neo4j")
    level = driver_log.level
    driver_log.setLevel(logging.ERROR)
    try:
        with GraphDatabase.driver(
            uri,
            auth=(user, password or ""),
            connection_timeout=timeout_s,
            connection_acquisition_timeout=timeout_s,
            max_transaction_retry_time=0,
        ) as driver:
            driver.verify_connectivity()
    except AuthError as e:
        reason = getattr(e, "message", None) or str(e)
        raise BoltAuthError(
            f"the Neo4j server at {uri} refused the credentials of user {user!r}: {reason}"
        ) from e
    except (ServiceUnavailable, DriverError, Neo4jError, OSError) as e:
        raise BoltUnavailableError(f"no Neo4j server answers Bolt at {uri}: {e}") from e
    finally:
        driver_log.setLevel(level)


def port_in_use(host: str, port: int, timeout_s: float = 0.5) -> bool:
    """Whether something accepts TCP connections on ``host:port``."""
    try:
        with socket.create_connection((host, port), timeout=timeout_s):
            return True
    except OSError:
        return False

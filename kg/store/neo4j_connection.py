"""Connecting the Neo4j backend: settings, the driver, the schema and clear errors.

Every failure of the driver reaches callers as a :class:`~kg.errors.StoreError` subclass that
names the server and the fix: :class:`Neo4jConnectionError` when nothing answers (within the
connection timeout), :class:`Neo4jAuthError` when the server refuses the credentials.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from typing import Any

from neo4j import Driver, GraphDatabase, ManagedTransaction, Session
from neo4j.exceptions import (
    AuthError,
    ClientError,
    DriverError,
    Neo4jError,
    ServiceUnavailable,
    SessionExpired,
)

from kg.errors import SchemaError, StoreError
from kg.neo4j_server.paths import ENV_PASSWORD, ENV_URI, ENV_USER
from kg.neo4j_server.settings import connection_settings
from kg.store import neo4j_cypher as cypher

FIX = (
    'start the dev server with `skillkg kb neo4j start` (then `eval "$(skillkg kb neo4j env)"`) '
    f"or point {ENV_URI} at a running server"
)
ACCESS_MODE_CODE = "Neo.ClientError.Statement.AccessMode"


class Neo4jConnectionError(StoreError):
    """No Neo4j server answers at the URI, or the connection was lost."""


class Neo4jAuthError(Neo4jConnectionError):
    """A Neo4j server answers but refuses the user name or password."""


class ReadOnlyError(StoreError):
    """A query that writes ran in a read-only session, and the server refused it."""


def resolve_connection(
    uri: str | None = None, user: str | None = None, password: str | None = None
) -> tuple[str, str, str | None]:
    """Fill in missing connection settings.

    Each setting missing here comes from :func:`kg.neo4j_server.settings.connection_settings`:
    the ``SKILLKG_NEO4J_URI`` / ``_USER`` / ``_PASSWORD`` variables when ``SKILLKG_NEO4J_URI``
    is set, else the running dev server's state file (the same source the test fixtures use).

    Returns:
        ``(uri, user, password)``.
    """
    fallback = connection_settings()
    return (
        uri or fallback.uri,
        user or fallback.user,
        password if password is not None else fallback.password,
    )


def connect(uri: str, user: str, password: str | None, timeout_s: float) -> Driver:
    """Return a driver that has reached the server and had the credentials accepted.

    Args:
        uri: Bolt URI.
        user: User name.
        password: Password (``None``: empty).
        timeout_s: Seconds to wait for a connection (and for a pooled one).

    Raises:
        Neo4jAuthError: If the server refuses the credentials.
        Neo4jConnectionError: If no server answers within ``timeout_s`` or the URI is invalid.
    """
    log = logging.getLogger("neo4j")
    level = log.level
    log.setLevel(logging.ERROR)  # the driver logs every failed attempt; we raise once
    driver = None
    try:
        driver = GraphDatabase.driver(
            uri,
            auth=(user, password or ""),
            connection_timeout=timeout_s,
            connection_acquisition_timeout=timeout_s,
            max_transaction_retry_time=timeout_s,
        )
        driver.verify_connectivity()
        return driver
    except AuthError as e:
        if driver is not None:
            driver.close()
        raise Neo4jAuthError(auth_message(uri, user, e)) from e
    except (ServiceUnavailable, DriverError, Neo4jError, OSError, ValueError) as e:
        if driver is not None:
            driver.close()
        raise Neo4jConnectionError(
            f"no Neo4j server answers at {uri} (waited up to {timeout_s:g} s): {e}; {FIX}"
        ) from e
    finally:
        log.setLevel(level)


def auth_message(uri: str, user: str, error: Exception) -> str:
    """The message of a refused login, naming the variables to check."""
    reason = getattr(error, "message", None) or str(error)
    return (
        f"the Neo4j server at {uri} refused user {user!r}: {reason}; check {ENV_USER} / "
        f"{ENV_PASSWORD} (`skillkg kb neo4j env` prints the dev server's)"
    )


@contextmanager
def driver_errors(uri: str, user: str) -> Iterator[None]:
    """Turn driver exceptions raised inside the block into :class:`StoreError` subclasses."""
    try:
        yield
    except AuthError as e:
        raise Neo4jAuthError(auth_message(uri, user, e)) from e
    except (ServiceUnavailable, SessionExpired) as e:
        raise Neo4jConnectionError(f"lost the Neo4j server at {uri}: {e}; {FIX}") from e
    except ClientError as e:
        if e.code == ACCESS_MODE_CODE:
            raise ReadOnlyError(
                f"the query writes, but ran read-only and the server refused it: {e.message}"
            ) from e
        raise StoreError(f"Neo4j at {uri} refused the query: {e.code}: {e.message}") from e
    except Neo4jError as e:
        raise StoreError(f"Neo4j at {uri} failed: {e.code}: {e.message}") from e
    except DriverError as e:
        raise StoreError(f"Neo4j driver error ({uri}): {e}") from e
    except (TypeError, ValueError, OverflowError) as e:
        if isinstance(e, StoreError | SchemaError):
            raise
        # The driver packs parameters before sending: a value Bolt cannot carry lands here.
        raise StoreError(f"cannot send a value to Neo4j at {uri}: {e}") from e


def ensure_schema(session: Session) -> None:
    """Create the ``(ns, name)`` uniqueness constraint and the name index if missing."""
    present = {record["name"] for record in session.run(cypher.SHOW_SCHEMA)}
    if {cypher.CONSTRAINT_NAME, cypher.NAME_INDEX_NAME} <= present:
        return
    for query in (cypher.CREATE_CONSTRAINT, cypher.CREATE_NAME_INDEX):
        try:
            session.run(query).consume()
        except ClientError as e:  # created meanwhile by another client: fine
            if "Schema" not in (e.code or ""):
                raise
    session.run(cypher.AWAIT_INDEXES).consume()


def run_query(
    session: Session, query: str, parameters: Mapping[str, object] | None, write: bool
) -> tuple[list[str], list[dict[str, Any]]]:
    """Run one query in a managed read (or write) transaction; return its keys and records.

    Records hold the driver's values (``Node``, ``Relationship``, ``Path`` included).
    """

    def work(tx: ManagedTransaction) -> tuple[list[str], list[dict[str, Any]]]:
        result = tx.run(query, dict(parameters or {}))
        return list(result.keys()), [dict(record.items()) for record in result]

    return session.execute_write(work) if write else session.execute_read(work)

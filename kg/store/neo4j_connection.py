"""Connecting the Neo4j backend: settings, the driver, the schema and clear errors.

Every failure of the driver reaches callers as a :class:`~kg.errors.StoreError` subclass that
names the server and the fix: :class:`Neo4jConnectionError` when nothing answers (within the
connection timeout), :class:`Neo4jAuthError` when the server refuses the credentials.
"""

from __future__ import annotations

import logging
import random
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, TypeVar

from neo4j import READ_ACCESS, WRITE_ACCESS, Driver, GraphDatabase, Session
from neo4j.exceptions import (
    AuthError,
    ClientError,
    DriverError,
    Neo4jError,
    ServiceUnavailable,
    SessionExpired,
    TransientError,
)

from kg.errors import EntityExistsError, SchemaError, StoreError
from kg.store import neo4j_cypher as cypher
from kg.store.neo4j_settings import ENV_PASSWORD, ENV_URI, ENV_USER, Neo4jSettings

#: Tries of a write that Neo4j aborts with a transient error (a deadlock between writers).
WRITE_ATTEMPTS = 5
T = TypeVar("T")

FIX = (
    "start the test server with `skillkg kb neo4j start`, or point "
    f"{ENV_URI} (or the address) at a running server"
)
ACCESS_MODE_CODE = "Neo.ClientError.Statement.AccessMode"
CONSTRAINT_CODE = "Neo.ClientError.Schema.ConstraintValidationFailed"


class Neo4jConnectionError(StoreError):
    """No Neo4j server answers at the URI, or the connection was lost."""


class Neo4jAuthError(Neo4jConnectionError):
    """A Neo4j server answers but refuses the user name or password."""


class ReadOnlyError(StoreError):
    """A query that writes ran in a read-only session, and the server refused it."""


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
        f"{ENV_PASSWORD} (or --user / --password)"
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
        if e.code == CONSTRAINT_CODE and "already exists" in (e.message or ""):
            raise EntityExistsError(_taken_name(e.message)) from e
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


def _taken_name(message: str | None) -> str:
    """The name in a uniqueness-constraint message (``... property `name` = 'x.o'``)."""
    text = message or ""
    marker = "`name` = '"
    start = text.find(marker)
    if start < 0:
        return "?"
    start += len(marker)
    return text[start : text.find("'", start)] or "?"


def ensure_schema(session: Session) -> None:
    """Create the uniqueness constraints and the name index if missing."""
    present = {record["name"] for record in session.run(cypher.SHOW_SCHEMA)}
    names = {cypher.CONSTRAINT_NAME, cypher.NAME_INDEX_NAME, cypher.LOCK_CONSTRAINT_NAME}
    if names <= present:
        return
    queries = (cypher.CREATE_CONSTRAINT, cypher.CREATE_NAME_INDEX, cypher.CREATE_LOCK_CONSTRAINT)
    for query in queries:
        try:
            session.run(query).consume()
        except ClientError as e:  # created meanwhile by another client: fine
            if "Schema" not in (e.code or ""):
                raise
    session.run(cypher.AWAIT_INDEXES).consume()


class Neo4jClient:
    """A connection to one namespace of a Neo4j database: sessions, transactions, errors.

    The base of :class:`~kg.store.neo4j.Neo4jStore`, which adds the knowledge-base methods.

    Args:
        settings: Where and as whom to connect.
        namespace: The store's namespace.
        batch_size: Rows per ``UNWIND`` batch of a write.
        create_schema: Create the constraints and the index if missing.
    """

    def __init__(
        self, settings: Neo4jSettings, namespace: str, batch_size: int, create_schema: bool
    ) -> None:
        self.settings = settings
        self.uri, self.user = settings.uri, settings.user
        self.namespace = namespace
        self.batch_size = batch_size
        self.database = settings.database or ""
        self._driver: Driver | None = connect(
            self.uri, self.user, settings.password, settings.connect_timeout_s
        )
        try:
            with self._errors(), self._driver.session(database=settings.database) as session:
                self.database = session.run("RETURN 1").consume().database or self.database
            if create_schema:
                with self._errors(), self._session(WRITE_ACCESS) as session:
                    ensure_schema(session)
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        """Close the driver (and its connections); the store cannot be used afterwards."""
        if self._driver is not None:
            self._driver.close()
            self._driver = None

    def _write(self, work: Callable[[Any], T]) -> T:
        """Run ``work(tx)`` in one write transaction, committed if it returns.

        Retried (with a short random back-off) when Neo4j aborts the transaction with a
        transient error, e.g. a deadlock it detected between concurrent writers: the
        transaction was rolled back, so running it again is safe.
        """
        for attempt in range(1, WRITE_ATTEMPTS + 1):
            try:
                with self._transaction() as tx:
                    answer = work(tx)
                    tx.commit()
                return answer
            except StoreError as error:
                if attempt == WRITE_ATTEMPTS or not isinstance(error.__cause__, TransientError):
                    raise
            time.sleep(random.uniform(0.05, 0.2) * attempt)
        raise AssertionError("unreachable")

    def _read(self, query: str, **params: object) -> list[Any]:
        with self._errors(), self._session(READ_ACCESS) as session:
            return list(session.run(query, params, ns=self.namespace))

    @contextmanager
    def _session(self, mode: str, **config: Any) -> Iterator[Any]:
        if self._driver is None:
            raise StoreError(f"{self!r} is closed")
        database = self.database or None
        with self._driver.session(database=database, default_access_mode=mode, **config) as s:
            yield s

    @contextmanager
    def _transaction(self) -> Iterator[Any]:
        with (
            self._errors(),
            self._session(WRITE_ACCESS) as session,
            session.begin_transaction() as tx,
        ):
            yield tx

    def _errors(self) -> Any:
        return driver_errors(self.uri, self.user)

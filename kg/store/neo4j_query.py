"""A user's Cypher query on the Neo4j store: read-only unless asked, bounded, streamed.

``skillkg kb query`` runs arbitrary Cypher, so the store guards what a query may do:

* **Read-only** (the default) is checked before anything runs: the query is planned with
  ``EXPLAIN`` and refused when its plan writes (query type other than ``r``) or reads files or
  URLs on the server (a ``LoadCSV`` operator): Neo4j runs ``LOAD CSV FROM 'file:///...'`` in a
  read-only session, as the server's user. It then runs in a read-only transaction, so the
  server refuses any write the plan did not show. The test server is also configured with
  file URLs off (:mod:`kg.neo4j_server`), for writes too.
* **Bounded**: at most ``limit`` rows are read (the driver pulls rows in batches on demand,
  so the server stops producing them when the client stops asking, and the transaction is
  rolled back), and the transaction carries a server-side timeout: Neo4j itself ends a query
  that runs longer, whatever it computes before its first row.
* **Streamed**: rows are handed over as they arrive, never collected in a list.

Example:
    >>> query = "UNWIND range(1, 10^7) AS i RETURN i"
    >>> with stream_cypher(kb, query, limit=3) as rows:  # doctest: +SKIP
    ...     [row["i"] for row in rows]
    [1, 2, 3]
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from typing import Any

from neo4j import READ_ACCESS, WRITE_ACCESS
from neo4j.exceptions import Neo4jError

from kg.errors import StoreError
from kg.store.neo4j_connection import Neo4jClient, ReadOnlyError

#: Rows a query returns unless the caller asks for more.
DEFAULT_LIMIT = 1000
#: Seconds a query may run on the server unless the caller allows more.
DEFAULT_TIMEOUT_S = 30.0
#: Rows the driver pulls per round trip.
FETCH_SIZE = 1000
#: Plan operators that read files or URLs on the server.
FILE_OPERATORS = ("LoadCSV",)
_TIMEOUT_CODES = (
    "Neo.ClientError.Transaction.TransactionTimedOut",
    "Neo.ClientError.Transaction.TransactionTimedOutClientConfiguration",
)


class QueryTimeoutError(StoreError):
    """The server ended a query that ran longer than its timeout."""


class CypherRows:
    """The rows of a running query (iterate once), its column names and whether it was cut.

    Attributes:
        keys: The column names.
        limit: The most rows handed over (``None``: all).
        truncated: Whether the query had more rows than ``limit`` (known once iterated).
        count: Rows handed over so far.
    """

    def __init__(self, result: Any, limit: int | None, timeout_s: float | None) -> None:
        self._result = result
        self.keys: list[str] = list(result.keys())
        self.limit = limit
        self.timeout_s = timeout_s
        self.truncated = False
        self.count = 0

    def finish(self) -> None:
        """Run the query to its end without handing over more rows (before a commit)."""
        with _query_errors(self.timeout_s):
            self._result.consume()

    def __iter__(self) -> Iterator[dict[str, Any]]:
        with _query_errors(self.timeout_s):
            for record in self._result:
                if self.limit is not None and self.count >= self.limit:
                    self.truncated = True
                    return
                self.count += 1
                yield dict(record.items())


@contextmanager
def stream_cypher(
    store: Neo4jClient,
    query: str,
    parameters: Mapping[str, object] | None = None,
    *,
    write: bool = False,
    limit: int | None = DEFAULT_LIMIT,
    timeout_s: float | None = DEFAULT_TIMEOUT_S,
) -> Iterator[CypherRows]:
    """Run a user's query (see the module docstring) and hand over its rows as they come.

    Args:
        store: The Neo4j store (its connection).
        query: Cypher text.
        parameters: Query parameters.
        write: Allow writes (and ``LOAD CSV``): the query runs in a write transaction,
            committed when the block ends without error, after the whole query has run (the
            row limit then only bounds what is handed over).
        limit: The most rows to hand over (``None``: all).
        timeout_s: Server-side transaction timeout in seconds (``None``: the server's).

    Raises:
        ReadOnlyError: If the query writes, or reads files or URLs, and ``write`` is false.
        QueryTimeoutError: If the server ended it after ``timeout_s``.
        StoreError: If the server refuses the query (syntax, unknown procedure, ...).
    """
    if limit is not None and (isinstance(limit, bool) or limit < 1):
        raise StoreError(f"the row limit must be a positive integer, got {limit!r}")
    if timeout_s is not None and timeout_s <= 0:
        raise StoreError(f"the timeout must be a positive number of seconds, got {timeout_s!r}")
    params = dict(parameters or {})
    fetch = FETCH_SIZE if limit is None else min(FETCH_SIZE, limit + 1)
    with store._errors():
        if not write:
            check_read_only(store, query, params)
        mode = WRITE_ACCESS if write else READ_ACCESS
        with (
            store._session(mode, fetch_size=fetch) as session,
            _query_errors(timeout_s),
            session.begin_transaction(timeout=timeout_s) as tx,
        ):
            rows = CypherRows(tx.run(query, params), limit, timeout_s)
            yield rows
            if write:
                rows.finish()
                tx.commit()


def check_read_only(store: Neo4jClient, query: str, parameters: Mapping[str, object]) -> None:
    """Plan the query (``EXPLAIN``, nothing runs) and refuse it if it writes or reads files.

    Raises:
        ReadOnlyError: Naming what the plan does and ``--write``.
        StoreError: If the query does not plan (a syntax error: the server's message).
    """
    with store._session(READ_ACCESS, notifications_min_severity="OFF") as session:
        summary = session.run("EXPLAIN " + query, dict(parameters)).consume()
    if summary.query_type not in (None, "r"):
        kinds = {"rw": "reads and writes", "w": "writes", "s": "changes the schema"}
        raise ReadOnlyError(
            f"the query {kinds.get(summary.query_type, 'writes')} (query type "
            f"{summary.query_type!r}); pass --write (write=True) to allow it"
        )
    found = sorted(op for op in _operators(summary.plan or {}) if op.startswith(FILE_OPERATORS))
    if found:
        raise ReadOnlyError(
            "the query reads files or URLs on the server (LOAD CSV: plan operator "
            f"{found[0].split('@')[0]}), which a read-only query may not do; pass --write "
            "(write=True) if you mean to import"
        )


def _operators(plan: Mapping[str, Any]) -> Iterator[str]:
    yield str(plan.get("operatorType", ""))
    for child in plan.get("children", ()):
        yield from _operators(child)


@contextmanager
def _query_errors(timeout_s: float | None) -> Iterator[None]:
    try:
        yield
    except Neo4jError as error:
        if error.code in _TIMEOUT_CODES:
            limit = "the server's timeout" if timeout_s is None else f"{timeout_s:g} s"
            raise QueryTimeoutError(
                f"the query ran past its timeout of {limit} and the server stopped it; allow "
                "more with --timeout (timeout_s=...), or bound the query (LIMIT)"
            ) from error
        raise

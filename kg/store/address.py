"""Opening a store from an address: ``kg.store.open(address)``.

One function opens every backend, for the environments (``gym.make(..., kb=ADDRESS)``), the
benchmarks and the command line (``skillkg kb ... --kb ADDRESS``):

=========================================== ===================================================
address                                     store
=========================================== ===================================================
``None``, ``"memory:"``                     the embedded store, empty (:class:`MemoryStore`)
``"sqlite:///abs/kb.sqlite"``,              the embedded store kept in a file, created when
``"sqlite:rel/kb.sqlite"``, a path ending   missing (:class:`~kg.store.sqlite.SqliteStore`);
``.sqlite``, ``.sqlite3`` or ``.db``        several processes may write it at once
``"bolt://host:7687?namespace=NS"`` (and    a namespace of a Neo4j database
``bolt+s``, ``bolt+ssc``, ``neo4j``,        (:class:`~kg.store.neo4j.Neo4jStore`); query keys
``neo4j+s``, ``neo4j+ssc``)                 ``namespace`` and ``database``, a user as
                                            ``bolt://user@host``; the password comes from
                                            ``password=`` or ``SKILLKG_NEO4J_PASSWORD``, never
                                            the address
``"rdf:"``, ``"rdf:PATH"``, a path ending   an RDF/OWL graph in memory (:class:`RdfStore`),
``.ttl``, ``.nt``, ``.n3``, ``.owl``,       read from the file when one is named
``.rdf`` or ``.jsonld``
=========================================== ===================================================

Anything else is refused by :func:`parse_address` with an :class:`AddressError` that names the
scheme and lists what is accepted; nothing is opened or created then.

Example:
    >>> import kg.store
    >>> kb = kg.store.open("memory:")
    >>> type(kb).__name__, kb.is_empty()
    ('MemoryStore', True)
    >>> parse_address("bolt://127.0.0.1:7687?namespace=envs").namespace
    'envs'
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Literal
from urllib.parse import parse_qs, unquote, urlsplit, urlunsplit

from kg.errors import StoreError

if TYPE_CHECKING:
    from kg.store.base import KnowledgeBase

#: URI schemes of the Neo4j driver.
NEO4J_SCHEMES: tuple[str, ...] = ("bolt", "bolt+s", "bolt+ssc", "neo4j", "neo4j+s", "neo4j+ssc")
#: File suffixes of the file backend.
FILE_SUFFIXES: tuple[str, ...] = (".sqlite", ".sqlite3", ".db")
#: File suffixes of RDF graphs.
RDF_SUFFIXES: tuple[str, ...] = (".ttl", ".nt", ".n3", ".owl", ".rdf", ".jsonld")
#: Query keys a Neo4j address may carry.
NEO4J_KEYS: tuple[str, ...] = ("namespace", "database")
ACCEPTED = (
    "memory: (the embedded store), sqlite:///PATH or a PATH ending "
    f"{'/'.join(FILE_SUFFIXES)} (a file), "
    f"{'|'.join(NEO4J_SCHEMES)}://HOST:PORT?namespace=NS (Neo4j), "
    f"rdf:[PATH] or a PATH ending {'/'.join(RDF_SUFFIXES)} (an RDF graph)"
)
_SCHEME = re.compile(r"^([A-Za-z][A-Za-z0-9+.-]*):")

Kind = Literal["memory", "file", "neo4j", "rdf"]


class AddressError(StoreError, ValueError):
    """A knowledge-base address that names no backend (the message lists the accepted ones)."""


@dataclass(frozen=True)
class StoreAddress:
    """A parsed knowledge-base address.

    Attributes:
        kind: ``memory``, ``file``, ``neo4j`` or ``rdf``.
        text: The address as given.
        path: The file (``file``; ``rdf`` when it names one).
        uri: The Bolt URI without query (``neo4j``).
        user: The user of ``bolt://user@host`` (``neo4j``).
        namespace: The ``?namespace=`` (``neo4j``).
        database: The ``?database=`` (``neo4j``).
    """

    kind: Kind
    text: str
    path: Path | None = None
    uri: str | None = None
    user: str | None = None
    namespace: str | None = None
    database: str | None = None


def parse_address(address: str | os.PathLike[str] | None) -> StoreAddress:
    """Parse a knowledge-base address without opening anything (see the module docstring).

    Raises:
        AddressError: Naming the scheme (or suffix) and what is accepted.
    """
    if address is None:
        return StoreAddress("memory", "memory:")
    if isinstance(address, os.PathLike):
        return _path_address(Path(address), str(address))
    if not isinstance(address, str):
        raise AddressError(
            f"a knowledge-base address must be a string or a path, got "
            f"{type(address).__name__}; accepted: {ACCEPTED}"
        )
    text = address.strip()
    match = _SCHEME.match(text)
    if match is None:
        if not text:
            raise AddressError(f"empty knowledge-base address; accepted: {ACCEPTED}")
        return _path_address(Path(text), address)
    scheme = match.group(1).lower()
    rest = text[match.end() :]
    if scheme == "memory":
        if rest:
            raise AddressError(f"{address!r}: 'memory:' takes nothing after the colon")
        return StoreAddress("memory", address)
    if scheme == "sqlite":
        return StoreAddress("file", address, path=_scheme_path(rest, address, "sqlite"))
    if scheme == "rdf":
        path = _scheme_path(rest, address, "rdf") if rest else None
        return StoreAddress("rdf", address, path=path)
    if scheme in NEO4J_SCHEMES:
        return _neo4j_address(address, text)
    raise AddressError(
        f"unknown knowledge-base address scheme {scheme!r} in {address!r}; accepted: {ACCEPTED}"
    )


def open_store(
    address: str | os.PathLike[str] | None = None,
    *,
    default_namespace: str | None = None,
    user: str | None = None,
    password: str | None = None,
    database: str | None = None,
    connect_timeout_s: float | None = None,
) -> KnowledgeBase:
    """Open the store an address names (``kg.store.open``; see the module docstring).

    Args:
        address: The address (``None``: an empty embedded store).
        default_namespace: The Neo4j namespace when the address names none (else
            ``"default"``).
        user: Neo4j user, unless the address names one (settings otherwise).
        password: Neo4j password (else ``SKILLKG_NEO4J_PASSWORD`` or the test server's).
        database: Neo4j database, unless the address names one.
        connect_timeout_s: Seconds to wait for a Neo4j server.

    Returns:
        The store; close it when done (``with kg.store.open(...) as kb:``).

    Raises:
        AddressError: If the address names no backend.
        StoreError: If the store cannot be opened (a missing folder or file, a file of
            another program, no Neo4j server, no password: each says what to do).
    """
    parsed = parse_address(address)
    if parsed.kind == "memory":
        from kg.store.memory import MemoryStore

        return MemoryStore()
    if parsed.kind == "file":
        from kg.store.sqlite import SqliteStore

        return SqliteStore(parsed.path)  # type: ignore[arg-type]
    if parsed.kind == "rdf":
        from kg.store.rdf import RdfStore

        return RdfStore() if parsed.path is None else RdfStore.load(parsed.path)
    from kg.store.neo4j import Neo4jStore

    return Neo4jStore(
        uri=parsed.uri,
        user=parsed.user or user,
        password=password,
        database=parsed.database or database,
        namespace=parsed.namespace or default_namespace,
        connect_timeout_s=connect_timeout_s,
    )


def neo4j_address(namespace: str, uri: str | None = None) -> str:
    """The address of a namespace on ``uri`` (default: the configured server's URI).

    Example:
        >>> neo4j_address("bench", "bolt://127.0.0.1:7687")
        'bolt://127.0.0.1:7687?namespace=bench'
    """
    from urllib.parse import quote

    if uri is None:
        from kg.store.neo4j_settings import load_settings

        uri = load_settings(require_password=False).uri
    return f"{uri}?namespace={quote(namespace, safe='')}"


def _path_address(path: Path, text: str) -> StoreAddress:
    suffix = path.suffix.lower()
    if suffix in FILE_SUFFIXES:
        return StoreAddress("file", text, path=path)
    if suffix in RDF_SUFFIXES:
        return StoreAddress("rdf", text, path=path)
    raise AddressError(
        f"{text!r} is not a knowledge-base address: a file must end "
        f"{', '.join(FILE_SUFFIXES + RDF_SUFFIXES)}; accepted: {ACCEPTED}"
    )


def _scheme_path(rest: str, address: str, scheme: str) -> Path:
    """The path of ``sqlite:`` / ``rdf:`` addresses: ``///abs`` or a relative path."""
    if rest.startswith("//"):
        authority, _, path = rest[2:].partition("/")
        if authority:
            raise AddressError(
                f"{address!r}: a {scheme} address names no host; use {scheme}:///ABSOLUTE/PATH "
                f"or {scheme}:RELATIVE/PATH"
            )
        rest = "/" + path
    if not rest or rest == "/":
        raise AddressError(f"{address!r}: name a file, e.g. {scheme}:///tmp/kb.{scheme}")
    return Path(unquote(rest)).expanduser()


def _neo4j_address(address: str, text: str) -> StoreAddress:
    parts = urlsplit(text)
    if parts.password is not None:
        raise AddressError(
            f"{parts.scheme}://...: do not put the password in the address (it would show in "
            "logs and process lists); pass password= or set SKILLKG_NEO4J_PASSWORD"
        )
    if not parts.hostname:
        raise AddressError(f"{address!r} names no host; e.g. bolt://127.0.0.1:7687?namespace=NS")
    try:
        parts.port  # noqa: B018 - raises on a bad port
    except ValueError as error:
        raise AddressError(f"{address!r}: {error}") from None
    if parts.path not in ("", "/") or parts.fragment:
        raise AddressError(
            f"{address!r}: a Neo4j address has no path; name the database with ?database=DB"
        )
    query = parse_qs(parts.query, keep_blank_values=True, strict_parsing=False)
    unknown = sorted(set(query) - set(NEO4J_KEYS))
    if unknown:
        raise AddressError(
            f"{address!r}: unknown key(s) {', '.join(unknown)}; a Neo4j address takes "
            f"{', '.join(NEO4J_KEYS)}"
        )
    values = {}
    for key, found in query.items():
        if len(found) != 1 or not found[0]:
            raise AddressError(f"{address!r}: give {key} exactly once, with a value")
        values[key] = found[0]
    netloc = parts.hostname if parts.port is None else f"{parts.hostname}:{parts.port}"
    if ":" in (parts.hostname or "") and not netloc.startswith("["):
        netloc = f"[{parts.hostname}]" + ("" if parts.port is None else f":{parts.port}")
    return StoreAddress(
        "neo4j",
        address,
        uri=urlunsplit((parts.scheme.lower(), netloc, "", "", "")),
        user=unquote(parts.username) if parts.username else None,
        namespace=values.get("namespace"),
        database=values.get("database"),
    )

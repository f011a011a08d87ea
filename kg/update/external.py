"""An external knowledge base over SPARQL, and retrieval as the SkillKG authors did it.

Two sources speak the same small interface (:class:`SparqlSource`: ``select(query)`` returns
the bindings):

* :class:`HttpEndpoint`: any SPARQL 1.1 protocol endpoint (POST, JSON results) — the
  loopback stand-in of :mod:`kg.sparql_server`, or DBpedia itself.
* :class:`LocalEndpoint`: a ``pyoxigraph`` store in this process (no server), e.g.
  :func:`kg.sparql_server.dataset.build_store`.

:func:`retrieve` looks every name up as the authors' construction code did: the name without
its layer suffix, first letter capitalised (``soy_sauce.o`` -> ``dbr:Soy_sauce``), following
``dbo:wikiPageRedirects``, and keeps the objects of the predicates whose local name ends in
``hypernym``, ``ingredient`` or ``typeof``, named back as knowledge-base entities.
"""

from __future__ import annotations

import json
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from kg.errors import KGError

DBR = "http://dbpedia.org/resource/"
DBO = "http://dbpedia.org/ontology/"
#: Relations fusion keeps (the end of the predicate's local name; paper section 4.3).
FUSED_RELATIONS: tuple[str, ...] = ("hypernym", "ingredient", "typeof")
#: Names looked up per query (a ``VALUES`` block).
BATCH = 100


class ExternalKBError(KGError):
    """An external knowledge base that cannot be queried."""


class EndpointUnavailableError(ExternalKBError, ConnectionError):
    """No SPARQL endpoint answers at the address (down, wrong URL, timed out)."""


class SparqlSource(Protocol):
    """Something that answers SPARQL SELECT queries."""

    #: Where the answers come from, for provenance (``sparql:URL``).
    source: str

    def select(self, query: str) -> list[dict[str, dict[str, str]]]:
        """The bindings of a SELECT query (SPARQL 1.1 JSON results' ``bindings``)."""
        ...


class HttpEndpoint:
    """A SPARQL 1.1 protocol endpoint over HTTP (POST ``application/sparql-query``).

    Args:
        url: The query URL, e.g. ``http://127.0.0.1:7878/query``.
        timeout_s: Seconds before a request counts as failed (connect and read).
    """

    def __init__(self, url: str, timeout_s: float = 10.0) -> None:
        parsed = urllib.parse.urlparse(url)
        if parsed.scheme not in ("http", "https") or not parsed.netloc:
            raise ExternalKBError(
                f"not a SPARQL endpoint URL: {url!r} (expected http://HOST:PORT/PATH)"
            )
        self.url, self.timeout_s = url, timeout_s
        self.source = f"sparql:{url}"

    def select(self, query: str) -> list[dict[str, dict[str, str]]]:
        """POSTs the query and returns its bindings.

        Raises:
            EndpointUnavailableError: Nothing answers (refused, timed out, DNS).
            ExternalKBError: The endpoint refused the query or answered something else.
        """
        request = urllib.request.Request(
            self.url,
            data=query.encode("utf-8"),
            headers={
                "Content-Type": "application/sparql-query",
                "Accept": "application/sparql-results+json",
            },
            method="POST",
        )
        try:
            with urllib.request.urlopen(request, timeout=self.timeout_s) as response:
                body = response.read()
        except urllib.error.HTTPError as e:
            detail = e.read().decode("utf-8", "replace")[:300]
            raise ExternalKBError(f"{self.url} refused the query (HTTP {e.code}): {detail}") from e
        except (TimeoutError, urllib.error.URLError, ConnectionError, OSError) as e:
            reason = getattr(e, "reason", e)
            raise EndpointUnavailableError(
                f"no SPARQL endpoint answers at {self.url} ({reason}); start the local one "
                "with `python -m kg.sparql_server start` or pass --endpoint URL"
            ) from e
        try:
            return json.loads(body.decode("utf-8"))["results"]["bindings"]
        except (ValueError, KeyError, TypeError) as e:
            raise ExternalKBError(f"{self.url} did not answer with SPARQL JSON results") from e


class LocalEndpoint:
    """A pyoxigraph store queried in this process (named graphs united as the default graph).

    Args:
        store: A ``pyoxigraph.Store``.
        source: The provenance label (default ``sparql:in-process``).
    """

    def __init__(self, store: Any, source: str = "sparql:in-process") -> None:
        self.store, self.source = store, source

    def select(self, query: str) -> list[dict[str, dict[str, str]]]:
        """Runs the query on the store; bindings in the JSON-results form."""
        import pyoxigraph as ox

        out = []
        results = self.store.query(query, use_default_graph_as_union=True)
        variables = list(results.variables)
        for solution in results:
            row: dict[str, dict[str, str]] = {}
            for var in variables:
                term = solution[var]
                if term is None:
                    continue
                kind = "uri" if isinstance(term, ox.NamedNode) else "literal"
                row[var.value] = {"type": kind, "value": term.value}
            out.append(row)
        return out


def resource_name(name: str) -> str:
    """``soy_sauce.o`` -> ``Soy_sauce`` (the authors' capitalised lookup key)."""
    base = name[:-2] if len(name) > 2 and name[-2] == "." else name
    base = base.strip().replace(" ", "_")
    return base[:1].upper() + base[1:]


#: Characters SPARQL does not allow inside ``<...>`` (percent-encoded, as DBpedia's IRIs do).
_IRI_ILLEGAL = {c: f"%{ord(c):02X}" for c in '<>"{}|\\^`'}


def _iri(term: str) -> str:
    return "<" + "".join(_IRI_ILLEGAL.get(c, c) for c in term.replace(" ", "_")) + ">"


@dataclass
class Retrieved:
    """What the external knowledge base holds about one name.

    Attributes:
        name: The knowledge-base name looked up.
        resource: The resource found (after a redirect), or ``None``.
        redirected: Whether a redirect was followed.
        facts: ``(relation, object IRI, predicate IRI)`` of the kept predicates.
        abstract: The resource's abstract, if any.
    """

    name: str
    resource: str | None = None
    redirected: bool = False
    facts: list[tuple[str, str, str]] = field(default_factory=list)
    abstract: str | None = None


def _relation(predicate: str, relations: Sequence[str]) -> str | None:
    local = predicate.rstrip("/").rsplit("/", 1)[-1].rsplit("#", 1)[-1].lower()
    return next((r for r in relations if local.endswith(r)), None)


def retrieve(
    source: SparqlSource,
    names: Iterable[str],
    relations: Sequence[str] = FUSED_RELATIONS,
) -> dict[str, Retrieved]:
    """Looks every name up (capitalised, redirects followed) and keeps the fused relations.

    Returns:
        ``name -> Retrieved`` for every name (``resource`` ``None``: string matching missed).

    Raises:
        EndpointUnavailableError: The endpoint does not answer.
    """
    names = list(dict.fromkeys(names))
    out = {n: Retrieved(n) for n in names}
    for start in range(0, len(names), BATCH):
        chunk = names[start : start + BATCH]
        keys: dict[str, list[str]] = {}
        for n in chunk:  # names that differ only in layer share a resource (room.o, room.l)
            keys.setdefault(DBR + resource_name(n), []).append(n)
        values = " ".join(_iri(k) for k in keys)
        query = (
            f"SELECT ?key ?s ?p ?o WHERE {{ VALUES ?key {{ {values} }} "
            f"OPTIONAL {{ ?key <{DBO}wikiPageRedirects> ?r }} "
            "BIND(COALESCE(?r, ?key) AS ?s) ?s ?p ?o }"
        )
        for row in source.select(query):
            predicate, obj = row["p"]["value"], row["o"]
            relation = _relation(predicate, relations)
            for name in keys.get(row["key"]["value"], ()):
                found = out[name]
                found.resource = row["s"]["value"]
                found.redirected = row["s"]["value"] != row["key"]["value"]
                if predicate == DBO + "abstract":
                    found.abstract = obj["value"]
                elif relation is not None and obj["type"] == "uri" and obj["value"].startswith(DBR):
                    found.facts.append((relation, obj["value"], predicate))
    for found in out.values():
        found.facts = sorted(set(found.facts))
    return out


def entity_name(iri: str, known: dict[str, str], layer: str = ".o") -> str:
    """A knowledge-base name for a DBpedia resource.

    The entity of the knowledge base with the same name (case and layer aside) if there is
    one (``dbr:Room`` -> ``room.l``), else the lower-cased resource name with ``layer``
    (``dbr:Jinhua_ham`` -> ``jinhua_ham.o``).

    Args:
        iri: The resource IRI.
        known: Lower-cased name without suffix -> knowledge-base name.
        layer: Suffix of a new entity.
    """
    local = urllib.parse.unquote(iri[len(DBR) :] if iri.startswith(DBR) else iri.rsplit("/", 1)[-1])
    key = local.lower().replace(" ", "_")
    return known.get(key, key + layer)


#: Layers a retrieved object may be named into (objects, agents, locations).
OBJECT_SUFFIXES: tuple[str, ...] = (".o", ".i", ".l")


def known_names(names: Iterable[str]) -> dict[str, str]:
    """``lower-cased name without suffix -> name`` of the objects, agents and locations.

    Tasks and actions are left out (``dbr:Drink`` is never ``drink.a``); on a clash the first
    name in sorted order wins.
    """
    out: dict[str, str] = {}
    for name in sorted(n for n in names if n.endswith(OBJECT_SUFFIXES)):
        base = name[:-2] if len(name) > 2 and name[-2] == "." else name
        out.setdefault(base.lower(), name)
    return out

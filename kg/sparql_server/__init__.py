"""A SPARQL endpoint on loopback standing in for DBpedia (paper, section 4.3).

An Oxigraph server (PyPI ``oxigraph``), read-only on ``http://127.0.0.1:<port>/query``,
serving what the SkillKG authors retrieved from DBpedia (``<SkillKG>/construction/``) and
WordNet's nouns; see ``README.md`` beside this file and :mod:`kg.sparql_server.dataset` for
exactly what it holds. :func:`start` / :func:`stop` / :func:`status` work like
:mod:`kg.neo4j_server` (a state file, one server per cache directory, stale state cleaned,
127.0.0.1 only, ``start`` returns once a query is answered). Command line:
``python -m kg.sparql_server start|stop|status|env``. Stores never import this package;
clients reach the endpoint over HTTP (:mod:`kg.update.external`), or in-process through
:func:`kg.sparql_server.dataset.build_store` where no server is needed.
"""

from kg.sparql_server.paths import ENV_ENDPOINT
from kg.sparql_server.server import (
    AlreadyRunningError,
    ServerInfo,
    SparqlServerError,
    endpoint_url,
    probe,
    start,
    status,
    stop,
)

__all__ = [
    "ENV_ENDPOINT",
    "AlreadyRunningError",
    "ServerInfo",
    "SparqlServerError",
    "endpoint_url",
    "probe",
    "start",
    "status",
    "stop",
]

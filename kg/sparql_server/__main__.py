"""``python -m kg.sparql_server start|stop|status|env``: the SPARQL dev server's command line."""

from kg.sparql_server.cli import sparql_app

sparql_app(prog_name="python -m kg.sparql_server")

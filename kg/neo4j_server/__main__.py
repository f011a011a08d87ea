"""``python -m kg.neo4j_server start|stop|status|env``: the dev server's command line."""

from kg.neo4j_server.cli import neo4j_app

neo4j_app(prog_name="python -m kg.neo4j_server")

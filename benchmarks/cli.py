"""The ``skillkg`` command.

It sits on the top floor: each package defines its own sub-commands (``kg`` defines ``kb`` and
``data``, ``skillkg_env.sim`` defines ``sim`` and ``demo``) and this module only mounts them,
so no lower package imports a higher one.
"""

from __future__ import annotations

import typer

from benchmarks.bench_cli import bench_app
from benchmarks.leaderboard.board import leaderboard_command
from benchmarks.submission.cli import validate_command
from kg.cli import kb_app
from kg.datasets.cli import data_app
from kg.kb_cli import register as register_kb_commands
from kg.neo4j_server.cli import neo4j_app
from kg.update.cli import register as register_update_command
from skillkg_env.sim.cli import demo_command, sim_app

app = typer.Typer(
    help="SkillKG-Gym: knowledge-based robotic manipulation environments and benchmarks.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)
register_kb_commands(kb_app)
register_update_command(kb_app)
kb_app.add_typer(neo4j_app, name="neo4j", help="Run the Neo4j test server.")
app.add_typer(kb_app, name="kb")
app.add_typer(data_app, name="data", help="Fetch the SkillKG data and build splits.")
app.add_typer(bench_app, name="bench")
app.add_typer(sim_app, name="sim")
app.command("demo")(demo_command)
app.command("leaderboard")(leaderboard_command)
app.command("validate")(validate_command)


def main() -> None:
    """Console-script entry point."""
    app()


if __name__ == "__main__":
    main()

"""The ``skillkg bench`` commands, one per benchmark.

Each benchmark module defines a plain ``command(...)`` function with typer options and this
module mounts it; the modules import their heavy dependencies (torch, MuJoCo, SB3) inside the
command, so ``skillkg --help`` stays fast. Unless given ``--out``, every command writes into a
new run directory under ``runs/`` (:mod:`benchmarks.common.runs`), never into ``results/``.
"""

from __future__ import annotations

import typer

from benchmarks import (
    alignment,
    evaluator_speed,
    extraction,
    link_prediction,
    link_prediction_budget,
    soak,
)
from benchmarks.rl import cli as rl_cli
from benchmarks.skill_transfer import cli as skill_transfer_cli
from benchmarks.skill_transfer import oracle_execution
from benchmarks.speed import env as env_speed
from benchmarks.speed import kb_query
from benchmarks.speed import physics as physics_speed

bench_app = typer.Typer(help="Run the benchmarks.", no_args_is_help=True)
bench_app.command("alignment")(alignment.command)
bench_app.command("env-speed")(env_speed.command)
bench_app.command("evaluator-speed")(evaluator_speed.command)
bench_app.command("kb-query")(kb_query.command)
bench_app.command("oracle")(oracle_execution.command)
bench_app.command("physics-speed")(physics_speed.command)
bench_app.command("rl")(rl_cli.command)
bench_app.command("skill-transfer")(skill_transfer_cli.command)
bench_app.command("extraction")(extraction.command)
bench_app.command("link-prediction")(link_prediction.command)
bench_app.command("link-prediction-budget")(link_prediction_budget.command)
bench_app.command("soak")(soak.command)

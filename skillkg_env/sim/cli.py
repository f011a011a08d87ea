"""The ``skillkg sim run`` and ``skillkg demo`` commands (the top-level command mounts them).

``run`` executes a task's action sequence in physics and prints what happened: the task's
ground-truth sequence, a prior template's sequence transferred to the task's objects (the
knowledge-base operation :func:`kg.transfer.transfer`, the way the paper's robot does it), or
any sequence a user writes (``--steps "pick(ur5.i, spoon.o, from stirring_area.l); ..."`` or
``--steps-file FILE``, one step a line, as :meth:`~kg.store.base.ActionStep.describe` prints
them), a wrong one included. A step that does not parse or names an unknown action, relation
or entity is an error (exit code 2) before anything runs.
``demo`` films one execution (front camera, 15 frames per second of simulated time) and writes
a PNG of the final frame beside the video.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Annotated, Any

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is first imported

import typer

from kg.errors import KGError
from kg.makedrink import build_make_drink_kb, ground_truth, load_catalogue
from kg.makedrink.model import Catalogue
from kg.store.base import ActionStep
from kg.transfer import transfer
from skillkg_env.execution import ExecutionResult, ExecutorContext
from skillkg_env.execution.steps import check_steps, parse_steps

sim_app = typer.Typer(help="Run make-drink tasks in the MuJoCo simulation.", no_args_is_help=True)


@sim_app.callback()
def _sim() -> None:
    """Run make-drink tasks in the MuJoCo simulation (``skillkg sim run --help``)."""


TaskOption = Annotated[str, typer.Option("--task", help="The task, e.g. Make_Coffee_a.")]
TemplateOption = Annotated[
    str | None,
    typer.Option(
        "--template", help="A prior template to transfer to the task (default: ground truth)."
    ),
]
StepsOption = Annotated[
    str | None,
    typer.Option(
        "--steps",
        help="Run exactly this sequence: steps as describe() prints them, separated by ';', "
        "e.g. 'pick(ur5.i, spoon.o, from stirring_area.l); stir(ur5.i, spoon.o, in cup.o)'.",
    ),
]
StepsFileOption = Annotated[
    Path | None,
    typer.Option(
        "--steps-file", help="Run the sequence in this file (one step a line, # comments)."
    ),
]
SeedOption = Annotated[int, typer.Option("--seed", help="Trial seed (randomisation).")]
FormatOption = Annotated[str, typer.Option("--format", help="Output format: table|json.")]
CatalogueOption = Annotated[
    Path | None,
    typer.Option("--catalogue", help="A make-drink catalogue TOML (default: the packaged one)."),
]


def _fail(message: str) -> typer.Exit:
    typer.secho(f"error: {message}", err=True, fg=typer.colors.RED)
    return typer.Exit(code=2)


def sequence_for(
    catalogue: Catalogue, task: str, template: str | None, steps: str | None = None
) -> list[ActionStep]:
    """The steps to execute: ``steps`` (text), the ground truth, or a transferred template.

    ``steps`` is checked against the task; without it, ``template`` is transferred to the
    task; without either, the task's ground truth runs.

    Raises:
        KeyError: If the task or the template is unknown.
        KGError: If the transfer fails.
        StepSyntaxError: If a step does not parse or does not fit the task.
    """
    target = catalogue.template(task)
    if steps is not None:
        sequence = parse_steps(steps)
        check_steps(catalogue, target, sequence)
        return sequence
    if template is None:
        return ground_truth(catalogue, target)
    prior = catalogue.template(template)
    kb = build_make_drink_kb(catalogue)
    return transfer(kb, prior.name, target.name)


def result_dict(
    task: str,
    template: str | None,
    seed: int,
    steps: list[ActionStep],
    result: ExecutionResult,
    measures: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The JSON form of an execution (what ``run --format json`` prints)."""
    goal_satisfied = not result.unmet_goal and all(s.success for s in result.steps)
    return {
        "task": task,
        "template": template,
        "seed": seed,
        "sequence": [step.describe() for step in steps],
        "success": result.success,
        "goal_satisfied": goal_satisfied and len(result.steps) == len(steps),
        "failure_reason": result.failure_reason,
        "unmet_goal": list(result.unmet_goal),
        "steps": [outcome.as_dict() for outcome in result.steps],
        "sim_time_s": round(result.sim_time_s, 3),
        "wall_time_s": round(result.wall_time_s, 3),
        "checks": [c.as_dict() for c in result.checks],
        "decided_by": list(result.decided_by),
        "success_measured": result.success_measured,
        "measures": measures or {},
    }


def _table(report: dict[str, Any]) -> str:
    lines = [
        f"task {report['task']}  sequence from "
        f"{report.get('source') or report['template'] or 'ground truth'}  "
        f"seed {report['seed']}",
        "",
        "  #  ok    sim s  step / failure",
    ]
    for step in report["steps"]:
        mark = "yes" if step["success"] else "NO"
        lines.append(f"{step['index']:3d}  {mark:4s} {step['sim_time_s']:6.2f}  {step['step']}")
        if step["failure_reason"]:
            lines.append(f"{'':17s}{step['failure_reason']}")
    skipped = len(report["sequence"]) - len(report["steps"])
    if skipped:
        lines.append(f"     ({skipped} step(s) not run)")
    checks = ", ".join(
        f"{c['name']} ({c['kind']}) {'ok' if c['passed'] else 'NOT met'}" for c in report["checks"]
    )
    lines += [
        "",
        f"goal checks: {checks or '-'}",
        f"goal satisfied: {'yes' if report['goal_satisfied'] else 'no'}",
        f"failure reason: {report['failure_reason'] or '-'} (decided by "
        f"{', '.join(report['decided_by']) or '-'})",
        f"simulated {report['sim_time_s']:.1f} s in {report['wall_time_s']:.1f} s wall",
    ]
    return "\n".join(lines)


def _execute(
    catalogue: Catalogue,
    task: str,
    template: str | None,
    seed: int,
    text: str | None = None,
    **kwargs,
):
    from skillkg_env.sim.executor import PhysicsExecutor  # mujoco is imported only here

    steps = sequence_for(catalogue, task, template, text)
    executor = PhysicsExecutor(ExecutorContext(catalogue, None), **kwargs)
    try:
        result = executor.execute(catalogue.template(task).name, steps, seed=seed)
    except BaseException:
        executor.close()
        raise
    return executor, steps, result


def steps_text(steps: str | None, steps_file: Path | None, template: str | None) -> str | None:
    """The sequence text of ``--steps`` or ``--steps-file``.

    At most one of them may be given, and not with a template.

    Raises:
        typer.Exit: Exit code 2 on conflicting options or an unreadable file.
    """
    given = [n for n, v in (("--steps", steps), ("--steps-file", steps_file)) if v is not None]
    if len(given) > 1 or (given and template is not None):
        raise _fail(f"give at most one of --template, --steps, --steps-file (got {given})")
    if steps_file is None:
        return steps
    try:
        return steps_file.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise _fail(f"cannot read --steps-file {steps_file}: {error}") from None


@sim_app.command("run")
def run_command(
    task: TaskOption,
    template: TemplateOption = None,
    steps: StepsOption = None,
    steps_file: StepsFileOption = None,
    seed: SeedOption = 0,
    fmt: FormatOption = "table",
    catalogue: CatalogueOption = None,
) -> None:
    """Execute a task's sequence in physics and print the outcome of every step."""
    if fmt not in ("table", "json"):
        raise typer.BadParameter(
            f"unknown format {fmt!r}; use table or json", param_hint="--format"
        )
    text = steps_text(steps, steps_file, template)
    try:
        cat = load_catalogue(catalogue) if catalogue else load_catalogue()
        executor, sequence, result = _execute(cat, task, template, seed, text)
    except (KeyError, KGError, ValueError) as error:
        message = error.args[0] if isinstance(error, KeyError) and error.args else error
        raise _fail(str(message)) from None
    measures = executor.last_goal.measures if executor.last_goal else {}
    executor.close()
    report = result_dict(task, template, seed, sequence, result, measures)
    report["source"] = "given steps" if text is not None else template or "ground truth"
    typer.echo(json.dumps(report, indent=2) if fmt == "json" else _table(report))


def demo_command(
    task: TaskOption = "Make_Coffee_a",
    seed: SeedOption = 0,
    video: Annotated[
        Path, typer.Option("--video", help="Where to write the MP4 (a PNG goes beside it).")
    ] = Path("demo.mp4"),
    template: TemplateOption = None,
    fps: Annotated[int, typer.Option("--fps", help="Frames per second of simulated time.")] = 15,
    catalogue: CatalogueOption = None,
) -> None:
    """Film one execution of a task in physics (MP4) and save its final frame (PNG)."""
    if fps < 1:
        raise typer.BadParameter("must be at least 1", param_hint="--fps")
    from skillkg_env.sim.render import save_png

    try:
        cat = load_catalogue(catalogue) if catalogue else load_catalogue()
        executor, _, result = _execute(cat, task, template, seed, record_video=True, fps=fps)
    except (KeyError, KGError, ValueError) as error:
        message = error.args[0] if isinstance(error, KeyError) and error.args else error
        raise _fail(str(message)) from None
    try:
        recorder = executor.video
        recorder.frames.append(recorder.snapshot(executor.world.data))
        path = recorder.save(video)
        png = save_png(recorder.frames[-1], video.with_suffix(".png"))
    finally:
        executor.close()
    verdict = "made" if result.success else f"failed ({result.failure_reason})"
    typer.echo(f"{task} seed {seed}: {verdict}; {len(recorder.frames)} frames")
    typer.echo(f"wrote {path} and {png}")

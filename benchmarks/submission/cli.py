"""The ``skillkg validate`` command: check result submissions, re-judging their episodes.

:mod:`benchmarks.cli` mounts :func:`validate_command` as ``skillkg validate``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from benchmarks.submission.validate import check_file

__all__ = ["expand_paths", "validate_command"]


def expand_paths(paths: list[Path]) -> list[Path]:
    """Files to check: each path itself, or a directory's ``*.json`` files (sorted)."""
    files: list[Path] = []
    for path in paths:
        files += sorted(path.glob("*.json")) if path.is_dir() else [path]
    return files


def validate_command(
    paths: Annotated[
        list[Path],
        typer.Argument(help="Submission JSON files, or directories of them (their *.json)."),
    ],
    resimulate: Annotated[
        int,
        typer.Option(
            min=0, help="Physics episodes per submission to simulate again (a seeded sample)."
        ),
    ] = 0,
    seed: Annotated[int, typer.Option(help="Seed of the re-simulated sample.")] = 0,
    catalogue: Annotated[
        Path | None,
        typer.Option(help="The make-drink catalogue the benchmark ran on (default: packaged)."),
    ] = None,
) -> None:
    """Validate result submissions: schema, recomputed figures, every episode re-judged.

    Exit code 1 when any submission has a problem (each one is named), 2 for bad options.
    """
    if catalogue is not None and not catalogue.is_file():
        raise typer.BadParameter(f"{catalogue} is not a file", param_hint="--catalogue")
    files = expand_paths(paths)
    empty = [p for p in paths if p.is_dir() and not any(p.glob("*.json"))]
    failed = 0
    for directory in empty:
        typer.secho(f"{directory}: no *.json submission files in it", err=True, fg="red")
    for path in files:
        verdict = check_file(path, resimulate=resimulate, seed=seed, catalogue=catalogue)
        for note in verdict.notes:
            typer.echo(f"{path}: note: {note}")
        if verdict.problems:
            failed += 1
            for problem in verdict.problems:
                typer.secho(f"{path}: {problem}", err=True, fg="red")
            continue
        checked = []
        if verdict.rejudged:
            checked.append(f"{verdict.rejudged} episodes re-judged")
        if verdict.resimulated:
            checked.append(f"{verdict.resimulated} re-simulated")
        typer.echo(f"ok {path}" + (f" ({', '.join(checked)})" if checked else ""))
    if failed or empty:
        typer.secho(
            f"{failed} of {len(files)} submission(s) invalid"
            + (
                f", {len(empty)} empty director{'y' if len(empty) == 1 else 'ies'}" if empty else ""
            ),
            err=True,
            fg="red",
        )
        raise typer.Exit(code=1)
    typer.echo(f"{len(files)} submission(s) valid")

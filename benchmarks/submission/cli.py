"""The ``skillkg validate`` command: check result submissions against the schema.

The lead mounts :func:`validate_command` in :mod:`benchmarks.cli` as ``skillkg validate``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from benchmarks.submission import validate_file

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
) -> None:
    """Validate result submissions (schema and recomputed metrics); exit 1 on any problem."""
    files = expand_paths(paths)
    empty = [p for p in paths if p.is_dir() and not any(p.glob("*.json"))]
    failed = 0
    for directory in empty:
        typer.secho(f"{directory}: no *.json submission files in it", err=True, fg="red")
    for path in files:
        problems = validate_file(path)
        if problems:
            failed += 1
            for problem in problems:
                typer.secho(f"{path}: {problem}", err=True, fg="red")
        else:
            typer.echo(f"ok {path}")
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

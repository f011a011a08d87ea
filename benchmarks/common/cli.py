"""Conventions of the ``skillkg bench`` commands (typer).

* A knowledge-base, data or argument error ends the command with exit code 2 and its message
  on stderr (:func:`run_or_exit`), never a traceback; a bad option is a
  :class:`typer.BadParameter` naming the option (exit code 2, before any work).
* Lists of names are comma-separated (:func:`names`), checked against the known ones.
* A command ends by printing its Markdown and writing its report (:func:`publish`).
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import typer

from benchmarks.common.report import write_report
from kg.errors import KGError

if TYPE_CHECKING:
    from benchmarks.common.backends import Backend

T = TypeVar("T")


def fail(message: str, code: int = 2) -> typer.Exit:
    """Print ``error: message`` on stderr and return the :class:`typer.Exit` to raise."""
    typer.secho(f"error: {message}", err=True, fg=typer.colors.RED)
    return typer.Exit(code=code)


def run_or_exit(benchmark: Callable[..., T], *args: object, **kwargs: object) -> T:
    """Run a benchmark; a knowledge-base or argument error exits with code 2 and its message."""
    try:
        return benchmark(*args, **kwargs)
    except (KGError, ValueError) as error:
        raise fail(str(error)) from error


def names(
    text: str, option: str, allowed: Collection[str] | None = None, what: str = "name"
) -> list[str]:
    """The comma-separated names of ``text`` (at least one, each once) for ``option``.

    Args:
        text: The option's value, e.g. ``"memory,rdf"``.
        option: The option, for the message (``"--backends"``).
        allowed: The known names (default: any name).
        what: What a name is, for the message (``"backend"``).

    Raises:
        typer.BadParameter: If ``text`` names nothing, a name twice, or an unknown name.
    """
    found = [name.strip() for name in text.split(",") if name.strip()]
    if not found:
        raise typer.BadParameter(f"name at least one {what}", param_hint=option)
    twice = sorted({name for name in found if found.count(name) > 1})
    if twice:
        raise typer.BadParameter(f"{what} {', '.join(twice)} named twice", param_hint=option)
    if allowed is not None:
        unknown = [name for name in found if name not in allowed]
        if unknown:
            raise typer.BadParameter(
                f"unknown {what} {', '.join(repr(n) for n in unknown)}; use {', '.join(allowed)}",
                param_hint=option,
            )
    return found


def publish(
    report: Any,
    out: Path,
    markdown: str,
    *,
    csv: Callable[[Path], Path] | None = None,
    plot: Callable[[Path], Path | None] | None = None,
) -> list[Path]:
    """Print ``markdown``, write the report and its companions, and name every file written.

    The files are those of :func:`~benchmarks.common.report.write_report`.

    Returns:
        The files written, the JSON first.
    """
    typer.echo(markdown)
    written = write_report(report, out, markdown=markdown, csv=csv, plot=plot)
    for path in written:
        typer.echo(f"wrote {path}")
    return written


def check_backend_option(backend: str, address: str | None, workers: int = 1) -> None:
    """Refuse a ``--backend`` / ``--address`` that cannot run (exit code 2), before any work.

    Raises:
        typer.Exit: Naming the problem and the fix (see
            :func:`benchmarks.common.backends.check_backend`).
    """
    from benchmarks.common.backends import BackendError, check_backend

    try:
        check_backend(backend, address, workers)
    except BackendError as error:
        raise fail(str(error)) from None


@contextmanager
def started_backend(backend: str, workers: int, address: str | None) -> Iterator[Backend]:
    """The backend, started (joined, for a Ray cluster); a failure to start exits with code 2.

    Start it before creating the run directory, so that a backend that cannot start leaves
    nothing behind.
    """
    from benchmarks.common.backends import BackendError, open_backend

    check_backend_option(backend, address, workers)
    try:
        runner = open_backend(backend, workers, address).__enter__()
    except BackendError as error:
        raise fail(str(error)) from None
    try:
        yield runner
    finally:
        runner.close()

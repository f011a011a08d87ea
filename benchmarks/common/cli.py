"""Conventions of the ``skillkg bench`` commands (typer).

* A knowledge-base, data or argument error ends the command with exit code 2 and its message
  on stderr (:func:`run_or_exit`), never a traceback.
* Lists of names are comma-separated (:func:`names`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

import typer

from kg.errors import KGError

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


def names(text: str, option: str) -> list[str]:
    """The comma-separated names of ``text`` (at least one), for the option ``option``.

    Raises:
        typer.BadParameter: If ``text`` names nothing.
    """
    found = [name.strip() for name in text.split(",") if name.strip()]
    if not found:
        raise typer.BadParameter("name at least one", param_hint=option)
    return found

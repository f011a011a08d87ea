"""The ``--catalogue FILE`` option every benchmark reading make-drink knowledge takes.

A benchmark loads the catalogue first, before it fits, trains or writes anything: a file
the loader refuses (:func:`kg.makedrink.load_catalogue`: missing, not TOML, a bad field, a
template no rule covers...) ends the command with exit code 2 and the loader's message
(:func:`load_or_exit`), and nothing is written. The report names the catalogue it ran on,
its path and SHA-256 (:func:`describe`), so that a figure can be traced to the exact file.

Example:
    >>> describe(None)["path"].endswith("make_drink.toml")
    True
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

if TYPE_CHECKING:
    from kg.makedrink import Catalogue

__all__ = ["CatalogueOption", "describe", "load_or_exit", "sha256"]

#: The typer option (``--catalogue FILE``; default: the packaged catalogue).
CatalogueOption = Annotated[
    Path | None,
    typer.Option(
        "--catalogue",
        help="A make-drink catalogue TOML (default: the packaged one; e.g. a novel-object "
        "catalogue of kg/makedrink/data/novel or of skillkg data novel-catalogue).",
    ),
]


def sha256(path: Path) -> str:
    """The SHA-256 of a file's bytes (hex)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def describe(path: str | Path | None) -> dict[str, str]:
    """``{"path": ..., "sha256": ...}`` of a catalogue file (``None``: the packaged one)."""
    from kg.makedrink import default_path

    resolved = Path(path) if path is not None else default_path()
    return {"path": str(resolved), "sha256": sha256(resolved)}


def load_or_exit(path: Path | None) -> Catalogue:
    """Load and validate a catalogue; the loader's error ends the command with exit code 2.

    Args:
        path: The file of ``--catalogue`` (``None``: the packaged catalogue).

    Raises:
        typer.Exit: Code 2, after printing the loader's message (file, line, entry, field).
    """
    from benchmarks.common.cli import fail
    from kg.errors import KGError
    from kg.makedrink import load_catalogue

    try:
        return load_catalogue(path)
    except (KGError, ValueError) as error:
        raise fail(f"--catalogue: {error}") from None

r"""``skillkg data novel-catalogue``: write a novel-object catalogue (:mod:`kg.makedrink.novel`).

Mounted in ``skillkg data`` by :mod:`kg.datasets.cli`. Any problem (an unknown level, more
beverages than the vocabulary names, a base catalogue with no prior for a task type, a bad
file) is one line on standard error and exit code 2; nothing is written then, and a file is
never left half-written (it is written beside ``--out`` and renamed into place).

Example:
    $ skillkg data novel-catalogue --seed 0 --beverages 10 --level distractors \\
        --out kg/makedrink/data/novel/distractors-0.toml
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Annotated

import typer

from kg.errors import KGError


def write_atomically(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file renamed into place.

    Raises:
        OSError: If the folder cannot be created or written; ``path`` is then unchanged.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="\n") as stream:
            stream.write(text)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def command(
    out: Annotated[Path, typer.Option("--out", help="The catalogue file to write (TOML).")],
    seed: Annotated[int, typer.Option("--seed", help="Seed of every random draw.")] = 0,
    beverages: Annotated[
        int, typer.Option("--beverages", help="How many new beverages (about 2.6 tests each).")
    ] = 10,
    level: Annotated[
        str,
        typer.Option(
            "--level",
            help="recombined, distractors, text-only or partial (see kg.makedrink.novel).",
        ),
    ] = "recombined",
    catalogue: Annotated[
        Path | None,
        typer.Option(
            "--catalogue", help="Base catalogue whose priors are kept (default: packaged)."
        ),
    ] = None,
    vocabulary: Annotated[
        Path | None,
        typer.Option("--vocabulary", help="Vocabulary to draw from (default: packaged)."),
    ] = None,
) -> None:
    """Write a catalogue of new beverages for a base catalogue's priors, at a difficulty level."""
    from kg.makedrink.novel import generate_novel

    try:
        if out.is_dir():
            raise ValueError(f"--out {out} is a directory; give the path of the file to write")
        made = generate_novel(seed, beverages, level, catalogue, vocabulary)
        write_atomically(out, made.text)
    except (KGError, ValueError, OSError) as error:
        typer.secho(f"error: {error}", err=True, fg=typer.colors.RED)
        raise typer.Exit(code=2) from None
    typer.echo(
        f"{out}: level {level}, seed {seed}: {len(made.beverages)} new beverages, "
        f"{len(made.tests)} test templates, {len(made.catalogue.priors())} priors"
    )


if __name__ == "__main__":  # pragma: no cover
    typer.run(command)

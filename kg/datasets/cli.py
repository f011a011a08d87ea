"""The ``skillkg data`` commands: fetch the published files, show counts, write a clean split.

The commands are thin: the work is done by :mod:`kg.datasets`. Errors of the ``kg`` package
(and bad option values) are printed as one line on standard error with exit status 2.

Example:
    $ skillkg data fetch
    $ skillkg data stats --variant split
    $ skillkg data split --seed 0 --out runs/splits/clean-seed0
    $ skillkg data novel-catalogue --seed 0 --beverages 10 --level distractors --out x.toml
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, TypeVar

import typer

from kg.datasets.fetch import DEFAULT_URL, fetch_skillkg
from kg.datasets.skillkg import VARIANTS, load_skillkg
from kg.datasets.split import make_clean_split, write_split
from kg.errors import KGError
from kg.makedrink.cli import command as novel_catalogue_command

T = TypeVar("T")

data_app = typer.Typer(
    help="Get and prepare the SkillKG data: download it, show its counts, write a clean split.",
    no_args_is_help=True,
)

DataOption = Annotated[
    Path | None,
    typer.Option(
        "--data",
        help="SkillKG data root (holding split/ and SkillKG-meta/) or one layout folder; "
        "default: $SKILLKG_DATA, else the fetch cache.",
    ),
]


def _run(action: Callable[[], T]) -> T:
    """Run ``action``; print a ``kg`` or value error as one line and exit with status 2."""
    try:
        return action()
    except (KGError, ValueError, OSError) as error:
        typer.echo(f"error: {error}", err=True)
        raise typer.Exit(code=2) from None


@data_app.command("fetch")
def fetch(
    dest: Annotated[
        Path | None,
        typer.Option("--dest", help="Where to put the data (default: the fetch cache)."),
    ] = None,
    url: Annotated[
        str, typer.Option("--url", help="Base URL of the repository's files (or a mirror).")
    ] = DEFAULT_URL,
    force: Annotated[bool, typer.Option("--force", help="Download valid files again.")] = False,
) -> None:
    """Download the SkillKG files from the original repository and check their SHA-256."""
    root = _run(lambda: fetch_skillkg(dest, base_url=url, force=force))
    typer.echo(f"SkillKG data in {root}")


@data_app.command("stats")
def stats(
    data: DataOption = None,
    variant: Annotated[
        str, typer.Option("--variant", help=f"One of {', '.join(VARIANTS)}.")
    ] = "meta",
) -> None:
    """Print the counts of one SkillKG folder as JSON."""
    loaded = _run(lambda: load_skillkg(data, variant=variant))
    typer.echo(json.dumps(loaded.stats(), indent=2))


@data_app.command("split")
def split(
    out: Annotated[Path, typer.Option("--out", help="Folder to write the split into.")],
    seed: Annotated[int, typer.Option("--seed", help="Seed of the shuffle.")] = 0,
    data: DataOption = None,
) -> None:
    """Write the leakage-free split of SkillKG-meta (12:1:1) in the split layout."""

    def build() -> tuple[dict[str, int], Path]:
        clean = make_clean_split(load_skillkg(data, variant="meta"), seed=seed)
        return clean.counts(), write_split(clean, out)

    counts, manifest = _run(build)
    typer.echo(" ".join(f"{name}={count}" for name, count in counts.items()))
    typer.echo(f"manifest: {manifest}")


data_app.command("novel-catalogue")(novel_catalogue_command)

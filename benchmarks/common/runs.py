"""Where a run writes: a run directory of its own, never the committed reference results.

``results/`` holds the reference results committed with the code; a quick, partial or
exploratory run must not overwrite them. Every ``skillkg bench`` command and the leaderboard
therefore write, unless given ``--out``, into a new directory under ``runs/`` (git-ignored;
``SKILLKG_RUNS`` moves it) named by the time and the benchmark, e.g.
``runs/20250101-120000-env-speed/``. Only ``skillkg leaderboard --update-results`` (a full
run, what ``make leaderboard`` does) writes into ``results/``.

Example:
    >>> import tempfile
    >>> new_run_dir("env-speed", Path(tempfile.mkdtemp())).name[-10:]
    '-env-speed'
"""

from __future__ import annotations

import os
from datetime import datetime
from pathlib import Path

#: Environment variable naming the directory that holds the run directories.
RUNS_ENV = "SKILLKG_RUNS"


def runs_root() -> Path:
    """The directory of the run directories: ``$SKILLKG_RUNS``, else ``runs`` (relative)."""
    return Path(os.environ.get(RUNS_ENV) or "runs")


def new_run_dir(name: str, root: Path | None = None) -> Path:
    """Create and return a fresh run directory ``<root>/<YYYYmmdd-HHMMSS>-<name>``.

    Args:
        name: The benchmark (``env-speed``, ``leaderboard``...).
        root: Where to create it (default: :func:`runs_root`).

    Returns:
        The new, empty directory (``-2``, ``-3``... appended when one of that second exists).
    """
    root = root or runs_root()
    stem = f"{datetime.now().strftime('%Y%m%d-%H%M%S')}-{name}"
    for attempt in range(1, 1000):
        path = root / (stem if attempt == 1 else f"{stem}-{attempt}")
        try:
            path.mkdir(parents=True)
        except FileExistsError:
            continue
        return path
    raise FileExistsError(f"no free run directory named {stem}-N under {root}")


def default_out(out: Path | None, name: str, filename: str | None = None) -> Path:
    """The path a command writes to: ``out``, else ``filename`` in a new run directory.

    With ``filename=None``, the new run directory itself.
    """
    if out is not None:
        return out
    run = new_run_dir(name)
    return run / filename if filename else run


def reference_results() -> Path:
    """The committed reference results of this checkout (``<repository>/results``)."""
    return Path(__file__).resolve().parents[2] / "results"


def is_reference(path: Path) -> bool:
    """Whether ``path`` is the reference results directory or inside it."""
    reference = reference_results().resolve()
    target = Path(path).resolve()
    return target == reference or reference in target.parents

"""Writing a benchmark's report: the JSON file and its companions beside it.

Every benchmark ends the same way: the report as JSON at ``out``, and beside it (same stem)
whatever else it renders: a Markdown table (``.md``), a CSV (``.csv``), a plot (``.png``).

Example:
    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "bench.json"
    >>> [p.name for p in write_report({"a": 1}, out, markdown="one table")]
    ['bench.json', 'bench.md']
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any


def write_json(report: Any, out: Path) -> Path:
    """Write ``report`` as indented JSON (parents created) and return the path.

    Values JSON cannot encode (numpy scalars, paths) are written as ``str``.
    """
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2, default=_encode) + "\n")
    return out


def _encode(value: Any) -> Any:
    if hasattr(value, "item"):  # numpy and torch scalars
        return value.item()
    return str(value)


def write_report(
    report: Any,
    out: Path,
    *,
    markdown: str | None = None,
    csv: Callable[[Path], Path] | None = None,
    plot: Callable[[Path], Path | None] | None = None,
) -> list[Path]:
    """Write the JSON report at ``out`` and its companions beside it.

    Args:
        report: The report (JSON-serialisable, see :func:`write_json`).
        out: Path of the JSON file; the companions share its stem.
        markdown: The Markdown rendering, written to ``out.with_suffix(".md")``.
        csv: Writes the CSV to the path it is given and returns it.
        plot: Draws the plot to the path it is given and returns it (``None``: nothing drawn).

    Returns:
        Every file written, the JSON first.
    """
    written = [write_json(report, out)]
    if markdown is not None:
        table = out.with_suffix(".md")
        table.write_text(markdown if markdown.endswith("\n") else markdown + "\n")
        written.append(table)
    if csv is not None:
        written.append(csv(out.with_suffix(".csv")))
    if plot is not None:
        figure = plot(out.with_suffix(".png"))
        if figure is not None:
            written.append(figure)
    return written

"""Checked reading of the tab-separated files of the SkillKG layouts.

Every problem raises :class:`~kg.errors.DataFormatError` (or
:class:`~kg.errors.DataNotFoundError` for a missing file) naming the file and the 1-based line.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

from kg.errors import DataFormatError, DataNotFoundError


def require_files(folder: Path, names: tuple[str, ...], layout: str) -> None:
    """Raise :class:`DataNotFoundError` naming every file of ``names`` missing in ``folder``."""
    missing = [name for name in names if not (folder / name).is_file()]
    if missing:
        raise DataNotFoundError(
            f"{folder} looks like the {layout} layout but lacks {', '.join(missing)}; "
            f"the {layout} layout needs {', '.join(names)}"
        )


def rows(path: Path, columns: tuple[str, ...], rest: bool = False) -> Iterator[tuple[int, list]]:
    """Yield ``(line number, fields)`` of a tab-separated file, checking every line.

    Blank lines are skipped. With ``rest`` the last column takes the rest of the line.
    """
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as error:
        line = raw[: error.start].count(b"\n") + 1
        raise DataFormatError(path, f"not UTF-8 text ({error.reason})", line=line) from None
    spec = "<TAB>".join(columns)
    for number, line in enumerate(text.split("\n"), start=1):
        line = line.removesuffix("\r")
        if not line.strip():
            continue
        fields = line.split("\t", len(columns) - 1) if rest else line.split("\t")
        if len(fields) != len(columns):
            raise DataFormatError(
                path,
                f"expected {len(columns)} tab-separated field(s) {spec}, found {len(fields)}: "
                f"{line[:80]!r}",
                line=number,
            )
        for column, value in zip(columns, fields, strict=True):
            if not value.strip():
                raise DataFormatError(path, f"empty {column} field ({spec})", line=number)
        yield number, fields


def require_rows(path: Path, count: int, what: str, spec: str) -> None:
    """Raise :class:`DataFormatError` when a file that must hold ``what`` holds nothing.

    A SkillKG file without a single row is a truncated download or a wrong file, never a
    knowledge base of zero triples.
    """
    if count == 0:
        raise DataFormatError(
            path, f"holds no {what} (expected lines {spec}); the file is empty or blank"
        )


def parse_id(value: str, path: Path, number: int) -> int:
    """Parse a non-negative integer id found on line ``number`` of ``path``."""
    if not value.isdigit():
        raise DataFormatError(path, f"id {value!r} is not a non-negative integer", line=number)
    return int(value)


def first_seen(seen: dict, key: object, path: Path, number: int, what: str) -> None:
    """Record where ``key`` was first seen; raise if it was seen before."""
    if key in seen:
        raise DataFormatError(
            path, f"duplicate {what} {key!r} (first on line {seen[key]})", line=number
        )
    seen[key] = number


def lookup(table: dict, key: object, path: Path, number: int, what: str, source: str) -> int:
    """Return ``table[key]``, or raise naming the unknown ``what`` and the ``source`` file."""
    try:
        return table[key]
    except KeyError:
        raise DataFormatError(path, f"unknown {what} {key!r} (not in {source})", number) from None

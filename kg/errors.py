"""Errors raised by the knowledge-graph package.

Every error names the problem and, where it comes from a file, the file and line.
"""

from __future__ import annotations

from pathlib import Path


class KGError(Exception):
    """Base class of every error of the ``kg`` package."""


class SchemaError(KGError, ValueError):
    """A name, suffix, relation or layer that the schema does not allow."""


class DataFormatError(KGError, ValueError):
    """A malformed data file.

    Args:
        path: The file.
        message: What is wrong.
        line: The 1-based line number, if the problem is on one line.
        entry: The entry (e.g. a TOML table) the problem is in, if any.
    """

    def __init__(
        self,
        path: str | Path,
        message: str,
        line: int | None = None,
        entry: str | None = None,
    ) -> None:
        self.path = Path(path)
        self.line = line
        self.entry = entry
        where = str(self.path)
        if line is not None:
            where += f":{line}"
        if entry is not None:
            where += f" [{entry}]"
        super().__init__(f"{where}: {message}")


class DataNotFoundError(KGError, FileNotFoundError):
    """A data directory or file that is missing, with a hint on how to provide it."""


class StoreError(KGError):
    """A knowledge-base operation that cannot be carried out."""


class UnknownEntityError(StoreError, KeyError):
    """An entity that the knowledge base does not hold."""

    def __init__(self, name: str) -> None:
        self.name = name
        super().__init__(name)

    def __str__(self) -> str:
        return f"unknown entity {self.name!r}"


class EntityExistsError(StoreError):
    """A write that must create an entity found one of that name already there."""

    def __init__(self, name: str) -> None:
        self.name = name
        super().__init__(f"entity {name!r} exists already; nothing was written")


class ArgumentError(KGError, ValueError):
    """An argument value a ``kg`` function or command does not accept."""

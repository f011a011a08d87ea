"""Fixtures of the make-drink tests: the packaged catalogue and broken copies of it."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from kg.makedrink import Catalogue, default_path, load_catalogue


@pytest.fixture(scope="session")
def catalogue() -> Catalogue:
    """The packaged catalogue."""
    return load_catalogue()


@pytest.fixture(scope="session")
def toml_text() -> str:
    """The packaged catalogue's text."""
    return default_path().read_text(encoding="utf-8")


def edit(text: str, header: str | None, old: str, new: str) -> str:
    """Replace the first ``old`` after the line ``header`` (or anywhere, if ``None``)."""
    start = 0 if header is None else text.index(f"\n{header}\n") + 1
    index = text.index(old, start)
    return text[:index] + new + text[index + len(old) :]


@pytest.fixture
def broken(tmp_path: Path, toml_text: str) -> Callable[..., Path]:
    """Write an edited catalogue: ``broken(header, old, new)`` or ``broken(text=...)``."""

    def write(
        header: str | None = None, old: str = "", new: str = "", text: str | None = None
    ) -> Path:
        content = text if text is not None else edit(toml_text, header, old, new)
        path = tmp_path / "make_drink.toml"
        path.write_text(content, encoding="utf-8")
        return path

    return write

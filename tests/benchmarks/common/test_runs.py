from __future__ import annotations

from datetime import datetime
from pathlib import Path

import pytest

from benchmarks.common import runs


class _Frozen(datetime):
    @classmethod
    def now(cls, tz=None):
        return cls(2025, 1, 2, 3, 4, 5)


def test_run_directories_are_new_and_named_by_time(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(runs, "datetime", _Frozen)
    names = [runs.new_run_dir("rl", tmp_path).name for _ in range(3)]
    assert names == ["20250102-030405-rl", "20250102-030405-rl-2", "20250102-030405-rl-3"]
    assert all((tmp_path / name).is_dir() for name in names)


def test_default_out(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(runs.RUNS_ENV, str(tmp_path))
    assert runs.default_out(Path("given.json"), "oracle", "oracle.json") == Path("given.json")
    out = runs.default_out(None, "oracle", "oracle.json")
    assert out.name == "oracle.json" and out.parent.parent == tmp_path and out.parent.is_dir()
    folder = runs.default_out(None, "rl")
    assert folder.parent == tmp_path and folder.name.endswith("-rl")


def test_the_reference_results_are_recognised(tmp_path: Path) -> None:
    reference = runs.reference_results()
    assert (reference / "LEADERBOARD.md").is_file()
    assert runs.is_reference(reference) and runs.is_reference(reference / "rl")
    assert not runs.is_reference(tmp_path) and not runs.is_reference(reference.parent / "runs")

"""The ``skillkg data`` commands, driven through typer's test runner."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from kg.datasets.cli import data_app
from kg.datasets.split import verify_manifest

from .conftest import make_meta_dir

runner = CliRunner()
data = pytest.mark.skillkg_data


@data
def test_split_command(data_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "clean"
    result = runner.invoke(
        data_app, ["split", "--seed", "0", "--out", str(out), "--data", str(data_root)]
    )
    assert result.exit_code == 0, result.output
    assert "train=11270 valid=939 test=939" in result.output
    assert str(out / "MANIFEST.sha256") in result.output
    assert verify_manifest(out) == []


@data
def test_stats_command(data_root: Path) -> None:
    result = runner.invoke(data_app, ["stats", "--data", str(data_root), "--variant", "split"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["test_in_train"] == 304


@data
def test_fetch_command(mirror: Path, tmp_path: Path) -> None:
    dest = tmp_path / "data"
    result = runner.invoke(data_app, ["fetch", "--dest", str(dest), "--url", mirror.as_uri()])
    assert result.exit_code == 0, result.output
    assert f"SkillKG data in {dest}" in result.output
    assert (dest / "SkillKG-meta" / "gt2id.txt").is_file()
    again = runner.invoke(
        data_app, ["fetch", "--dest", str(dest), "--url", "file:///nowhere", "--force"]
    )
    assert again.exit_code == 2
    assert "could not download" in again.output


def test_errors_are_one_line_with_status_2(tmp_path: Path) -> None:
    result = runner.invoke(data_app, ["stats", "--data", str(tmp_path / "nope")])
    assert result.exit_code == 2
    assert "error:" in result.output and "Traceback" not in result.output
    bad = runner.invoke(data_app, ["stats", "--data", str(tmp_path), "--variant", "x"])
    assert bad.exit_code == 2 and "split, meta, skillkg" in bad.output


def test_split_command_on_a_small_source(tmp_path: Path) -> None:
    source = make_meta_dir(tmp_path / "meta")
    out = tmp_path / "out"
    result = runner.invoke(data_app, ["split", "--out", str(out), "--data", str(source)])
    assert result.exit_code == 0, result.output
    assert (out / "split.json").is_file()


def test_help_lists_the_commands() -> None:
    result = runner.invoke(data_app, ["--help"])
    assert result.exit_code == 0
    for command in ("fetch", "split", "stats"):
        assert command in result.output

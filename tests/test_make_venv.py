"""One environment per clone: two clones side by side each run their own code.

``make venv`` (``.ci/make_venv.py``) shares the dependencies between clones and gives every
clone its own ``.venv`` with its own editable install. The test copies this working tree twice,
builds both environments on the dependency cache that ``make venv`` built for these pins, and
checks that each ``.venv`` imports its own clone's packages and runs its own console scripts.
It needs that cache (it never downloads); in CI ``make venv`` has built it before the tests.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

from tests.conftest import REPO_ROOT


def _script() -> ModuleType:
    spec = importlib.util.spec_from_file_location("make_venv", REPO_ROOT / ".ci" / "make_venv.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _cache() -> Path:
    default = Path.home() / ".cache" / "skillkg-gym"
    return Path(os.environ.get("SKILLKG_CACHE") or default)


def _copy_tree(destination: Path) -> None:
    """The working tree's files (tracked and untracked, not ignored) copied to ``destination``."""
    listed = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
        cwd=REPO_ROOT, capture_output=True, check=True,
    ).stdout.decode().split("\0")  # fmt: skip
    for name in filter(None, listed):
        source = REPO_ROOT / name
        if source.is_file():
            target = destination / name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target)


def test_two_clones_each_run_their_own_tree(tmp_path: Path) -> None:
    make_venv = _script()
    deps = _cache() / "deps" / make_venv.dependency_key(REPO_ROOT)
    if not (deps / make_venv.COMPLETE).is_file():
        message = f"no dependency environment at {deps}: run `make venv` first"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    clones = [tmp_path / "clone-a", tmp_path / "clone-b"]
    for clone in clones:
        _copy_tree(clone)
        (clone / "kg" / "_which_clone.py").write_text(f"NAME = {clone.name!r}\n")
    # Each clone on its own: a PYTHONPATH (a worktree under test) would shadow its code.
    env = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}
    for clone in clones:  # built one after the other, as two developers would
        subprocess.run(
            [sys.executable, ".ci/make_venv.py", "--cache", str(_cache())],
            cwd=clone, check=True, capture_output=True, timeout=600, env=env,
        )  # fmt: skip
    for clone in clones:
        python = clone / ".venv" / "bin" / "python"
        code = "import kg, kg._which_clone as w; print(kg.__file__); print(w.NAME)"
        out = subprocess.run(
            [python, "-c", code], capture_output=True, text=True, cwd=tmp_path, env=env
        )
        assert out.returncode == 0, out.stderr
        where, name = out.stdout.split()
        assert Path(where).is_relative_to(clone) and name == clone.name
        pytest_version = subprocess.run(
            [clone / ".venv" / "bin" / "pytest", "--version"],
            capture_output=True,
            text=True,
            env=env,
        )
        assert pytest_version.returncode == 0, pytest_version.stderr
        skillkg = (clone / ".venv" / "bin" / "skillkg").read_text().splitlines()[0]
        assert skillkg.startswith(f"#!{python}")  # the clone's own script and interpreter
    assert not (make_venv.site_packages(deps) / "kg").exists()  # the shared part holds no code

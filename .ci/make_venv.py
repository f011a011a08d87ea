"""Build this clone's ``.venv``: its own interpreter and code, dependencies shared between clones.

``make venv`` (and so ``make test``, ``make leaderboard`` and ``.ci/run``) runs this script with
the system Python (standard library only). Two layers:

* **The dependencies**, once per set of pins: a virtual environment in
  ``$SKILLKG_CACHE/deps/<key>`` (``key``: a hash of ``constraints.txt``, the Python version and
  the machine) holding every dependency of ``pyproject.toml`` (the ``dev`` and ``ray`` extras
  included) at the pinned versions, and never this project itself. The first clone with new
  pins builds it from the package index (minutes); a file lock lets clones that start together
  wait for it.
* **This clone's ``.venv``**, in seconds: a small virtual environment whose ``site-packages``
  holds a ``.pth`` that adds the dependencies' ``site-packages`` to ``sys.path``, the console
  scripts of the dependencies (``pytest``, ``ruff``, ``pip``) rewritten to run this
  ``.venv``'s interpreter, and the editable install of this clone (``pip install -e``, which
  also adds, to this clone only, any dependency ``pyproject.toml`` gained since).

So ``.venv/bin/python`` of clone A imports clone A's code even while clone B's ``.venv`` uses
the same dependencies: the editable install, the only part that names a source tree, is per
clone. The script ends by checking exactly that (``import kg`` must come from this clone).

Usage: ``python3 .ci/make_venv.py [--cache DIR] [--venv DIR]``.
"""

from __future__ import annotations

import argparse
import fcntl
import hashlib
import os
import platform
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Marks a finished dependency environment (an interrupted build is started again).
COMPLETE = ".complete"
#: Records, in a clone's ``.venv``, what it was built from (dependency key and pyproject hash).
MARKER = ".skillkg-venv"
#: The ``.pth`` file that puts the shared dependencies on ``sys.path``.
PTH = "_skillkg_dependencies.pth"
#: Packages of this project, which must never be installed into the shared dependencies.
PACKAGES = ("kg", "agents", "skillkg_env", "benchmarks")
#: The optional extras the dev environment and CI install (tests use Ray: ``--backend ray``).
EXTRAS = ("dev", "ray")


def base_python() -> str:
    """The interpreter to build environments from (the base one when run from a venv)."""
    return getattr(sys, "_base_executable", None) or sys.executable


def dependency_key(root: Path = ROOT) -> str:
    """A hash of the pins, the Python version and the machine (16 hex digits)."""
    digest = hashlib.sha256((root / "constraints.txt").read_bytes())
    digest.update(f"{sys.version}|{platform.machine()}|{platform.system()}".encode())
    return digest.hexdigest()[:16]


def requirements(root: Path = ROOT) -> list[str]:
    """Every dependency of ``pyproject.toml``, those of the :data:`EXTRAS` included."""
    project = tomllib.loads((root / "pyproject.toml").read_text())["project"]
    optional = project.get("optional-dependencies", {})
    return [*project["dependencies"], *(dep for extra in EXTRAS for dep in optional.get(extra, []))]


def site_packages(venv: Path) -> Path:
    """The ``site-packages`` directory of a virtual environment."""
    version = f"python{sys.version_info.major}.{sys.version_info.minor}"
    return venv / "lib" / version / "site-packages"


def _run(*command: str | Path, log: Path | None = None) -> None:
    """Run a command; on failure print its output (or the log) and exit with its code."""
    result = subprocess.run([str(c) for c in command], capture_output=True, text=True)
    if log is not None:
        log.write_text(result.stdout + result.stderr)
    if result.returncode != 0:
        sys.stderr.write(result.stdout + result.stderr)
        sys.exit(f"make_venv: {' '.join(map(str, command))} failed ({result.returncode})")


def ensure_dependencies(cache: Path, root: Path = ROOT) -> Path:
    """The shared dependency environment for these pins, built first if needed."""
    deps = cache / "deps" / dependency_key(root)
    deps.parent.mkdir(parents=True, exist_ok=True)
    with open(f"{deps}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # a clone starting beside us waits for the build
        if not (deps / COMPLETE).is_file():
            print(f"==> building the dependencies in {deps} (first time for these pins)")
            shutil.rmtree(deps, ignore_errors=True)
            _run(base_python(), "-m", "venv", deps)
            pip = deps / "bin" / "pip"
            _run(pip, "install", "--quiet", "--upgrade", "pip", "wheel", "setuptools")
            listed = deps / "requirements.txt"
            listed.write_text("\n".join(requirements(root)) + "\n")
            _run(pip, "install", "--quiet", "-c", root / "constraints.txt", "-r", listed)
            own = [p for p in PACKAGES if (site_packages(deps) / p).exists()]
            if own:
                sys.exit(f"make_venv: {deps} must not hold this project ({own})")
            (deps / COMPLETE).write_text(dependency_key(root) + "\n")
    return deps


def _clone_scripts(deps: Path, venv: Path) -> None:
    """Give ``venv/bin`` the dependencies' console scripts, running ``venv``'s interpreter."""
    prefix = f"#!{deps / 'bin' / 'python'}".encode()
    python = f"#!{venv / 'bin' / 'python'}\n".encode()
    for script in sorted((deps / "bin").iterdir()):
        target = venv / "bin" / script.name
        if target.exists() or target.is_symlink() or script.name.startswith(("python", "activate")):
            continue
        content = script.read_bytes()
        first, _, rest = content.partition(b"\n")
        if first.startswith(prefix):  # a Python console script of the dependencies
            target.write_bytes(python + rest)
            target.chmod(0o755)
        elif os.access(script, os.X_OK) and not content.startswith(b"#!"):
            target.symlink_to(script)  # a binary (ruff)


def ensure_venv(venv: Path, deps: Path, root: Path = ROOT) -> bool:
    """Make ``venv`` this clone's environment on ``deps``; ``False`` when it already was.

    A ``.venv`` built from other dependencies or another ``pyproject.toml`` is built again
    (seconds); an old layout's link to a shared environment is removed (the link, not what it
    points to).
    """
    pyproject = hashlib.sha256((root / "pyproject.toml").read_bytes()).hexdigest()[:16]
    wanted = f"{deps.name} {pyproject}\n"
    marker = venv / MARKER
    if not venv.is_symlink() and marker.is_file() and marker.read_text() == wanted:
        return False
    if venv.is_symlink() or venv.is_file():
        venv.unlink()
    else:
        shutil.rmtree(venv, ignore_errors=True)
    _run(base_python(), "-m", "venv", "--without-pip", venv)
    packages = site_packages(venv)
    (packages / PTH).write_text(f"import site; site.addsitedir({str(site_packages(deps))!r})\n")
    _clone_scripts(deps, venv)
    pip = (venv / "bin" / "python", "-m", "pip", "install", "--quiet", "--no-build-isolation")
    editable = f"{root}[{','.join(EXTRAS)}]"
    _run(*pip, "-c", root / "constraints.txt", "-e", editable, log=venv / "editable.log")
    marker.write_text(wanted)
    return True


def check(venv: Path, root: Path = ROOT) -> Path:
    """The file ``import kg`` loads in ``venv``; exits unless it is this clone's."""
    result = subprocess.run(
        [str(venv / "bin" / "python"), "-c", "import kg; print(kg.__file__)"],
        capture_output=True,
        text=True,
        cwd="/",  # not the clone: the import must come from the installation
    )
    found = Path(result.stdout.strip()) if result.returncode == 0 else None
    if found is None or root.resolve() not in found.resolve().parents:
        sys.exit(f"make_venv: {venv}/bin/python imports kg from {found}, not from {root}")
    return found


def main() -> None:
    """Command-line entry point (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default_cache = os.environ.get("SKILLKG_CACHE") or Path.home() / ".cache" / "skillkg-gym"
    parser.add_argument("--cache", type=Path, default=Path(default_cache))
    parser.add_argument("--venv", type=Path, default=ROOT / ".venv")
    args = parser.parse_args()
    venv = args.venv.absolute()
    deps = ensure_dependencies(args.cache.absolute())
    if ensure_venv(venv, deps):
        print(f"==> {venv}: this clone's code on the dependencies in {deps}")
    check(venv)


if __name__ == "__main__":
    main()

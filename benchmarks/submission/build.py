"""Building result submissions: one agent's result on one benchmark, in a comparable form.

A submission (schema: ``benchmarks/schemas/submission.schema.json``) names the agent, its
version, the git commit of the code it ran with, the seeds, the benchmark, the machine and the
command, and gives the metrics as mean, sample std and per-seed values. Skill-transfer
submissions also carry every episode (seed x template x trial), from which validation
(:mod:`benchmarks.submission.validate`) recomputes the accuracies and re-judges each episode.

Example:
    >>> from benchmarks.submission import make_submission, validate_submission
    >>> submission = make_submission(report, "transe")  # doctest: +SKIP
    >>> validate_submission(submission)  # doctest: +SKIP
    []
"""

from __future__ import annotations

import json
import shlex
import subprocess
import sys
from collections.abc import Mapping, Sequence
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

from benchmarks.common.stats import spread
from benchmarks.submission.checks import RANKING_KEYS, episode_accuracies
from benchmarks.submission.validate import BENCHMARKS, SCHEMA_VERSION, validate_submission

__all__ = ["export", "git_commit", "make_submission", "submission_filename"]


def git_commit(root: Path | None = None) -> tuple[str, bool]:
    """The git SHA of HEAD and whether the working tree is dirty.

    Raises:
        ValueError: If ``root`` (default: this checkout) is not a git working tree.
    """
    root = root or Path(__file__).resolve().parents[2]
    try:
        sha = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True,
                             text=True, check=True, timeout=30).stdout.strip()  # fmt: skip
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                                cwd=root, capture_output=True, text=True, check=True,
                                timeout=30).stdout  # fmt: skip
    except (OSError, subprocess.SubprocessError) as error:
        raise ValueError(
            f"cannot read the git commit of {root} ({error}); pass commit= explicitly"
        ) from error
    return sha, bool(status.strip())


def _agent_version(agent: str) -> str:
    """The agent class's ``version`` attribute, else the version of the package providing it."""
    if ":" in agent:
        import importlib

        module, _, attr = agent.partition(":")
        try:
            version = getattr(getattr(importlib.import_module(module), attr), "version", None)
        except (ImportError, AttributeError):
            version = None
        if isinstance(version, str) and version:
            return version
        dists = metadata.packages_distributions().get(module.split(".")[0], [])
        if dists:
            return metadata.version(dists[0])
    try:
        return metadata.version("skillkg-gym")
    except metadata.PackageNotFoundError:
        return "0+unknown"


def _link_prediction_metrics(entry: Mapping[str, object], setting: str) -> dict[str, object]:
    runs = entry["runs"]
    summary = entry.get("summary", {})
    metrics: dict[str, object] = {}
    for key in RANKING_KEYS:
        per_seed = [float(run[setting]["both"][key]) for run in runs]  # type: ignore[index,union-attr]
        mean, std = spread(per_seed)
        stated = summary.get(f"{setting}/{key}", {"mean": mean, "std": std})  # type: ignore[union-attr]
        metrics[key] = {"mean": stated["mean"], "std": stated["std"], "per_seed": per_seed}
    return metrics


def _episodes(entry: Mapping[str, object]) -> list[dict[str, object]]:
    records = entry.get("episodes") or entry.get("records") or entry.get("choices") or []
    return [
        {
            "seed": int(r["seed"]),
            "template": str(r["template"]),
            **({"task_type": str(r["task_type"])} if r.get("task_type") is not None else {}),
            "trial": int(r.get("trial", 0)),
            "chosen": str(r["chosen"]),
            "sequence_correct": bool(r["sequence_correct"]),
            "execution_success": r.get("execution_success"),
            "failure_reason": r.get("failure_reason"),
            **({"reset_seed": int(r["reset_seed"])} if r.get("reset_seed") is not None else {}),
        }
        for r in records  # type: ignore[union-attr]
    ]


def _accuracy(values: Sequence[float], stated: Mapping[str, object] | None) -> dict[str, object]:
    """The report's stated figure where it has one (for validation to check), else ``values``."""
    mean, std = spread(values)
    stated = stated or {}
    return {
        "mean": stated.get("mean", mean),
        "std": stated.get("std", std),
        "per_seed": list(stated.get("per_seed", values)),  # type: ignore[call-overload]
    }


def make_submission(
    report: Mapping[str, object],
    agent: str,
    *,
    version: str | None = None,
    commit: str | None = None,
    dirty: bool | None = None,
    command: str | None = None,
    machine: Mapping[str, object] | None = None,
) -> dict[str, object]:
    """Turn one agent's entry of a benchmark report into a submission.

    Args:
        report: A report of :func:`benchmarks.link_prediction.run_benchmark` or
            :func:`benchmarks.skill_transfer.run_symbolic` (``report["agents"][agent]``).
        agent: The agent's key in ``report["agents"]``.
        version: Agent version (default: its class's ``version``, else its package's version).
        commit: Git SHA (default: HEAD of this checkout, with ``dirty`` read from git too).
        dirty: Whether the tree had uncommitted changes (default: read from git with commit).
        command: The command line (default: this process's ``sys.argv``).
        machine: Machine description (default: the report's, else this machine's).

    Returns:
        The submission dict (stated figures copied from the report; not validated here).

    Raises:
        ValueError: If the report's benchmark is unknown or it has no entry for ``agent``.
    """
    benchmark = report.get("benchmark")
    if benchmark not in BENCHMARKS:
        raise ValueError(f"report benchmark {benchmark!r} is not one of {', '.join(BENCHMARKS)}")
    agents = report.get("agents") or {}
    if agent not in agents:  # type: ignore[operator]
        raise ValueError(f"no agent {agent!r} in the report; it has: {', '.join(agents)}")  # type: ignore[arg-type]
    entry = agents[agent]  # type: ignore[index]
    if commit is None:
        commit, found_dirty = git_commit()
        dirty = found_dirty if dirty is None else dirty
    if machine is None:
        from benchmarks.common.machine import machine_info

        machine = report.get("machine") or machine_info()  # type: ignore[assignment]
    submission: dict[str, object] = {
        "schema_version": SCHEMA_VERSION,
        "agent": agent,
        "version": version or _agent_version(agent),
        "commit": commit,
        **({"dirty": dirty} if dirty is not None else {}),
        "seeds": [],
        "benchmark": benchmark,
        "machine": dict(machine),  # type: ignore[arg-type]
        "command": command or shlex.join([Path(sys.argv[0]).name, *sys.argv[1:]]),
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
    }
    if benchmark == "link_prediction":
        submission["seeds"] = [int(run["seed"]) for run in entry["runs"]]
        submission["split"] = str(report["split"])
        for key in ("checksums", "protocol"):
            if key in report:
                submission[key] = report[key]
        submission["metrics"] = {
            **_link_prediction_metrics(entry, "filtered"),
            "raw": _link_prediction_metrics(entry, "raw"),
        }
        return submission
    episodes = _episodes(entry)
    seeds = sorted({int(e["seed"]) for e in episodes})
    execution = str(report.get("execution", "none"))
    submission.update(seeds=seeds, execution=execution)
    if report.get("env_id"):
        submission["env_id"] = str(report["env_id"])
    if "tests" in report:
        submission["templates"] = list(report["tests"])  # type: ignore[call-overload]
    sequence, executed = episode_accuracies(episodes, seeds, execution != "none")
    submission["metrics"] = {
        "sequence_accuracy": _accuracy(sequence, entry.get("sequence_accuracy")),
        "execution_accuracy": None
        if executed is None
        else _accuracy(executed, entry.get("execution_accuracy")),
    }
    submission["episodes"] = episodes
    return submission


def submission_filename(submission: Mapping[str, object]) -> str:
    """``benchmark[__split]__agent.json`` with characters unsafe in file names replaced."""
    parts = [submission["benchmark"], submission.get("split"), submission["agent"]]
    safe = ["".join(c if c.isalnum() or c in "-_." else "-" for c in str(p)) for p in parts if p]
    return "__".join(safe) + ".json"


def export(
    report: Mapping[str, object],
    out_dir: Path,
    *,
    agents: Sequence[str] | None = None,
    version: str | None = None,
    commit: str | None = None,
    command: str | None = None,
) -> list[Path]:
    """Write one validated submission file per agent of a benchmark report.

    Args:
        report: A link-prediction or skill-transfer report.
        out_dir: Directory for the files (created); names from :func:`submission_filename`.
        agents: Only these agents (default: every agent of the report).
        version: Agent version for every file (default: per agent, see :func:`make_submission`).
        commit: Git SHA (default: HEAD of this checkout).
        command: The command line that produced the report.

    Returns:
        The paths written.

    Raises:
        ValueError: If a submission does not validate (nothing is written then).
    """
    dirty = None
    if commit is None:
        commit, dirty = git_commit()
    submissions = []
    for agent in agents or list(report["agents"]):  # type: ignore[call-overload]
        submission = make_submission(report, agent, version=version, commit=commit,
                                     dirty=dirty, command=command)  # fmt: skip
        problems = validate_submission(submission)
        if problems:
            raise ValueError(f"submission of {agent!r} is invalid: " + "; ".join(problems))
        submissions.append(submission)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for submission in submissions:
        path = out_dir / submission_filename(submission)
        path.write_text(json.dumps(submission, indent=2) + "\n")
        paths.append(path)
    return paths

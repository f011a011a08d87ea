"""Reports of the physical skill-transfer benchmark: Markdown table, CSV, bar plot."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

from benchmarks.common import report as common_report
from benchmarks.skill_transfer.symbolic import PAPER_TABLE3


def _pct(entry: dict[str, Any]) -> str:
    return f"{100 * entry['mean']:.2f} ± {100 * entry['std']:.2f}"


def _catalogue_line(report: dict[str, Any]) -> list[str]:
    """The catalogue the run used (path and SHA-256), and a blank line; none if unrecorded."""
    catalogue = report.get("catalogue")
    if not catalogue:
        return []
    return [f"Catalogue: `{catalogue['path']}` (SHA-256 `{catalogue['sha256']}`).", ""]


def markdown_table(report: dict[str, Any]) -> str:
    """Per agent: sequence / execution accuracy beside the paper's Table 3, then the bounds."""
    lines = [
        f"Skill transfer on {len(report['tests'])} make-drink test templates, "
        f"{report['trials']} physics trial(s) each, {report['seeds']} seed(s) "
        f"(`{report['env_id']}`, mean ± std over seeds, percent).",
        "",
        *_catalogue_line(report),
        "| agent | sequence acc. | execution acc. | execution acc., measured checks only "
        "| paper sequence | paper execution | failure reasons |",
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    rows = dict(report["agents"])
    rows["oracle bound"] = report["oracle"]
    rows["scripted ground truth"] = report["scripted_ground_truth"]
    for name, entry in rows.items():
        paper = PAPER_TABLE3.get(name)
        failures = ", ".join(f"{k} x{v}" for k, v in entry["failure_reasons"].items()) or "-"
        lines.append(
            f"| {name} | {_pct(entry['sequence_accuracy'])} | {_pct(entry['execution_accuracy'])}"
            f" | {_pct(entry['execution_accuracy_measured'])}"
            f" | {paper[0] if paper else '-'} | {paper[1] if paper else '-'} | {failures} |"
        )
    lines += [
        "",
        "Execution accuracy counts an episode a success when every step ran and every goal "
        "check holds; the measured-only column leaves out the checks that are declared rules "
        "(carbonation foaming over: no physical model), keeping those read from the simulated "
        "state.",
    ]
    types = sorted({t for e in rows.values() for t in e["by_task_type"]})
    lines += [
        "",
        "Per task type (sequence / execution, percent, all seeds):",
        "",
        "| agent | " + " | ".join(types) + " |",
        "|---|" + "---:|" * len(types),
    ]
    for name, entry in rows.items():
        cells = []
        for t in types:
            by = entry["by_task_type"].get(t)
            cells.append(
                f"{100 * by['sequence_accuracy']:.1f} / {100 * by['execution_accuracy']:.1f}"
                if by
                else "-"
            )
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    timing = report["timing"]
    goals = ", ".join(f"{k}: {'met' if v else 'NOT met'}" for k, v in report["goals"].items())
    lines += [
        "",
        f"Goals: {goals or '-'}.",
        run_line(timing),
    ]
    return "\n".join(lines) + "\n"


def run_line(timing: dict[str, Any]) -> str:
    """The table's last line: how the run went (backend, wall times; differs between runs)."""
    where = timing.get("backend", "pool")
    if where == "ray":
        where = f"ray at {timing.get('address', 'local')}, {timing.get('cpus')} CPU(s)"
    else:
        where = f"{where}, {timing['workers']} worker(s)"
    return (
        f"Run: {timing['distinct_episodes']} distinct physics episodes for "
        f"{timing['episodes']} records ({where}), mean {timing['mean_episode_wall_s']} s wall "
        f"per episode, {timing['wall_s']} s in all."
    )


def write_csv(report: dict[str, Any], path: Path) -> Path:
    """One row per agent (and the bounds): the mean and std of both accuracies."""
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = dict(report["agents"])
    rows["oracle"] = report["oracle"]
    rows["scripted_ground_truth"] = report["scripted_ground_truth"]
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(
            ["agent", "sequence_mean", "sequence_std", "execution_mean", "execution_std"]
        )
        for name, entry in rows.items():
            seq, exe = entry["sequence_accuracy"], entry["execution_accuracy"]
            writer.writerow([name, seq["mean"], seq["std"], exe["mean"], exe["std"]])
    return path


def plot(report: dict[str, Any], path: Path) -> Path:
    """Grouped bars (sequence, execution) with std error bars and the paper's figures."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    names = [*report["agents"], "oracle"]
    entries = [*(report["agents"][n] for n in names[:-1]), report["oracle"]]
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(1.3 * len(names) + 2, 4))
    for offset, key, label in (
        (-0.2, "sequence_accuracy", "sequence"),
        (0.2, "execution_accuracy", "execution"),
    ):
        means = [100 * e[key]["mean"] for e in entries]
        stds = [100 * e[key]["std"] for e in entries]
        ax.bar(x + offset, means, 0.4, yerr=stds, capsize=3, label=label)
    for i, name in enumerate(names):
        paper = PAPER_TABLE3.get(name)
        if paper:
            ax.plot([i - 0.4, i], [paper[0]] * 2, "k--", lw=1)
            ax.plot([i, i + 0.4], [paper[1]] * 2, "k:", lw=1)
    ax.set_xticks(x, names, rotation=20)
    ax.set_ylabel("accuracy (%)")
    ax.set_ylim(0, 105)
    ax.set_title("Skill transfer in physics (dashes: the paper's Table 3)")
    ax.legend(loc="lower right")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def write_report(report: dict[str, Any], path: Path) -> list[Path]:
    """The JSON report and, beside it, its Markdown table, CSV and plot."""
    return common_report.write_report(
        report,
        path,
        markdown=markdown_table(report),
        csv=lambda out: write_csv(report, out),
        plot=lambda out: plot(report, out),
    )

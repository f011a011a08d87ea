"""The link-prediction report rendered: its Markdown table (beside the paper's Table 2) and plot.

:func:`write_report` writes the JSON report of :func:`benchmarks.link_prediction.run_benchmark`
with both beside it, through :func:`benchmarks.common.report.write_report`.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["PAPER_TABLE2", "markdown_table", "plot", "write_report"]

#: The paper's Table 2 (filtered or raw is not stated), in percent.
PAPER_TABLE2: dict[str, dict[str, float]] = {
    "distmult": {"mrr": 34.33, "hits_at_1": 20.76, "hits_at_3": 41.38, "hits_at_10": 59.61},
    "transe": {"mrr": 41.29, "hits_at_1": 23.70, "hits_at_3": 49.83, "hits_at_10": 72.25},
    "line-bfs": {"mrr": 73.84, "hits_at_1": 64.31, "hits_at_3": 76.68, "hits_at_10": 88.12},
}


def markdown_table(report: dict[str, object]) -> str:
    """The results beside the paper's Table 2 (percent, mean ± std over seeds)."""
    lines = [
        f"Link prediction on the {report['split']} split ({report['entities']} entities; "
        f"train/valid/test {report['triples']['train']}/{report['triples']['valid']}/"  # type: ignore[index]
        f"{report['triples']['test']}): filtered, both sides, realistic ranks.",  # type: ignore[index]
        "",
        "| agent | MRR | Hits@1 | Hits@3 | Hits@10 | MR | raw MRR | epochs (budget) | "
        "train s/seed | paper MRR |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    fired = []
    for agent, entry in report["agents"].items():  # type: ignore[union-attr]
        s, budget = entry["summary"], entry.get("budget", {})

        def pct(key: str, s: dict = s) -> str:
            return f"{100 * s[key]['mean']:.2f} ± {100 * s[key]['std']:.2f}"

        paper = PAPER_TABLE2.get(agent, {}).get("mrr")
        epochs = s.get("epochs_run")
        run = "—" if epochs is None else f"{epochs['mean']:.0f} ({budget.get('epochs', '?')})"
        lines.append(
            f"| {agent} | {pct('filtered/mrr')} | {pct('filtered/hits_at_1')} | "
            f"{pct('filtered/hits_at_3')} | {pct('filtered/hits_at_10')} | "
            f"{s['filtered/mr']['mean']:.1f} | {pct('raw/mrr')} | {run} | "
            f"{s['train_seconds']['mean']:.1f} | {'—' if paper is None else f'{paper:.2f}'} |"
        )
        if budget.get("safety_net_fired"):
            fired.append(f"{agent} ({budget['safety_net_fired']} run(s))")
    lines += [
        "",
        "Epochs: mean epochs trained over the seeds (early stopping on valid MRR) and the "
        "epoch budget; budgets selected on validation (see the JSON's `budget.selection`). "
        + (
            f"The wall-clock safety net fired for {', '.join(fired)}: those figures depend on "
            "the machine."
            if fired
            else "The wall-clock safety net fired in no run."
        ),
    ]
    return "\n".join(lines) + "\n"


def plot(report: dict[str, object], path: Path) -> Path:
    """Bar chart of filtered MRR and Hits@k per agent with error bars over seeds."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    agents = list(report["agents"])  # type: ignore[arg-type]
    keys = ("mrr", "hits_at_1", "hits_at_3", "hits_at_10")
    fig, ax = plt.subplots(figsize=(7, 3.5))
    width = 0.8 / len(keys)
    for k, key in enumerate(keys):
        means = [report["agents"][a]["summary"][f"filtered/{key}"]["mean"] for a in agents]  # type: ignore[index]
        stds = [report["agents"][a]["summary"][f"filtered/{key}"]["std"] for a in agents]  # type: ignore[index]
        xs = [i + (k - 1.5) * width for i in range(len(agents))]
        ax.bar(xs, means, width, yerr=stds, capsize=3, label=key)
    ax.set_xticks(range(len(agents)), agents)
    ax.set_ylim(0, 1)
    ax.set_ylabel("filtered, realistic")
    ax.set_title(f"Link prediction, {report['split']} split")
    ax.legend(ncols=4, fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def write_report(report: dict[str, object], out: Path) -> list[Path]:
    """Write the JSON report, its Markdown table (``.md``) and its plot (``.png``) beside it."""
    from benchmarks.common.report import write_report as write

    return write(report, out, markdown=markdown_table(report), plot=lambda path: plot(report, path))

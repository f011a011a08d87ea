"""Rendering of the alignment benchmark's report: Markdown tables and the threshold plot."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from benchmarks.alignment import METHODS


def _pm(entry: dict[str, Any], scale: float = 1.0) -> str:
    return f"{entry['mean'] * scale:.3f} ± {entry['std'] * scale:.3f}"


def _table(section: dict[str, Any], held_out: str) -> list[str]:
    lines = [
        f"| method | Hits@1 | Hits@10 | MRR | P | R | F1 (threshold from {held_out}) "
        f"| threshold | oracle F1 | {held_out} Hits@1 | {held_out} P | {held_out} R "
        f"| {held_out} F1 | selected |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for method in METHODS:
        m = section["methods"][method]
        chosen = []
        if "depth" in m:
            chosen.append(f"depth {','.join(map(str, m['depth']))}")
        if "weight" in m:
            chosen.append(f"w {','.join(f'{w:g}' for w in m['weight'])}")
        if "models" in m:
            strengths = ",".join(format(model["l2"], "g") for model in m["models"])
            chosen.append(f"L2 {strengths}")
            chosen.append(
                "LINE-BFS " + ",".join("used" if u else "not used" for u in m["line_bfs_used"])
            )
        lines.append(
            f"| {method} | {_pm(m['hits_at_1'])} | {_pm(m['hits_at_10'])} | {_pm(m['mrr'])} "
            f"| {_pm(m['precision'])} | {_pm(m['recall'])} | {_pm(m['f1'])} "
            f"| {_pm(m['threshold'])} | {_pm(m['oracle_f1'])} | {_pm(m['valid_hits_at_1'])} "
            f"| {_pm(m['valid_precision'])} | {_pm(m['valid_recall'])} | {_pm(m['valid_f1'])} "
            f"| {'; '.join(chosen) or '-'} |"
        )
    return lines


def _defaults(chosen: dict[str, Any]) -> str:
    parts = [f"method {chosen['method']}", f"threshold {chosen['threshold']:.2f}"]
    if chosen.get("weight") is not None:
        parts.append(f"string weight {chosen['weight']:g}")
    if chosen.get("depth") is not None:
        parts.append(f"LINE-BFS depth {chosen['depth']}")
    if "model" in chosen:
        used = "with" if "line-bfs" in chosen["model"]["features"] else "without"
        parts.append(f"the model of seed {chosen['model_seed']} ({used} LINE-BFS)")
    return ", ".join(parts)


def markdown(report: dict[str, Any]) -> str:
    """The report as Markdown: one table per benchmark, then the goals."""
    syn, gold, goals = report["synthetic"], report["gold"], report["goals"]
    views = syn["views"][0]
    margin, f1 = goals["synthetic_hits_at_1_margin"], goals["gold_f1"]
    lines = [
        "# Entity alignment",
        "",
        f"Seeds {report['seeds']}; {report['seconds']:.0f} s on {report['machine']['cpus']} "
        f"CPUs ({report['machine']['processor']}). Selection (LINE-BFS depth, weight, "
        "threshold; the knowledge aligner's weights, L2 and threshold by cross-validation) on "
        "validation data only; numbers on the held-out part, mean ± std over "
        "seeds. *Oracle F1* is the curve's maximum on the held-out part (not a result).",
        "",
        "## Synthetic two views (SkillKG-meta; test split)",
        "",
        f"Seed 0: {views['view_a_entities']} / {views['view_b_entities']} entities in views "
        f"A / B, {views['counterpart_pairs']} counterpart pairs ({views['seeds']} seeds, "
        f"{views['valid_pairs']} valid, {views['test_pairs']} test), "
        f"{views['test_unmatched']} test queries without counterpart, "
        f"{views['candidates']} candidates, {views['renamed']:.0%} of view B renamed.",
        "",
        *_table(syn, "valid"),
        "",
        f"## Hand-checked gold set ({gold['pairs']} rows; test rows)",
        "",
        f"Test: {gold['test']['queries']} queries, {gold['test']['with_counterpart']} with a "
        f"counterpart, {gold['candidates']} candidates; thresholds and weights from the "
        f"{gold['dev']['queries']} dev rows.",
        "",
        *_table(gold, "dev"),
        "",
        "## Goals",
        "",
        f"- Synthetic Hits@1 above string similarity by >= {margin['goal']:.2f}: "
        + ", ".join(
            f"{m} {_pm(margin[m])} ({'met' if margin[f'met_{m}'] else 'NOT met'})"
            for m in METHODS[1:]
        )
        + ".",
        f"- Gold F1 >= {f1['goal']:.2f} (at the dev-selected threshold; method chosen by dev "
        f"F1): {f1['best_method']} {_pm(f1['f1'])} ({'met' if f1['met'] else 'NOT met'}).",
        "",
        f"Fusion's defaults (`kg.update.fusion`), from the gold dev rows: "
        f"{_defaults(report['fusion_defaults'])}.",
    ]
    return "\n".join(lines) + "\n"


def plot(report: dict[str, Any], path: Path) -> Path:
    """Precision, recall and F1 against the threshold (seed 0, held-out parts)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    colours = {
        "string": "tab:gray",
        "line-bfs": "tab:blue",
        "combined": "tab:red",
        "knowledge": "tab:green",
    }
    for ax, key, title in (
        (axes[0], "synthetic", "synthetic two views (test)"),
        (axes[1], "gold", "hand-checked gold (test)"),
    ):
        for method in METHODS:
            m = report[key]["methods"][method]
            curve = m["curve_seed0"]
            colour = colours[method]
            ax.plot(curve["threshold"], curve["f1"], color=colour, label=f"{method} F1")
            ax.plot(curve["threshold"], curve["precision"], color=colour, ls=":", lw=1)
            ax.plot(curve["threshold"], curve["recall"], color=colour, ls="--", lw=1)
            ax.axvline(m["threshold"]["values"][0], color=colour, lw=0.8, alpha=0.5)
        ax.set_title(title)
        ax.set_xlabel("similarity threshold (LINE-BFS: 1 - D / D_max; knowledge: sigmoid)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("F1 (solid), precision (dotted), recall (dashed)")
    axes[1].legend(loc="upper right", fontsize=8)
    fig.suptitle("Threshold rule: align a query to its best candidate when similarity >= t")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path

"""The RL baselines' report as Markdown: template selection, then primitives, then notes."""

from __future__ import annotations

from typing import Any

from benchmarks.rl import PRIMITIVE_ENV, TEMPLATE_ENV


def _pct(entry: dict[str, Any] | None) -> str:
    if not entry:
        return "—"
    return f"{100 * entry['mean']:.2f} ± {100 * entry['std']:.2f}"


def _row(cells: list[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def _template_rows(report: dict[str, Any], physics: bool) -> list[str]:
    header = ["agent", "test sequence acc.", "test execution acc. (symbolic)"]
    header += ["test execution acc. (physics)"] if physics else []
    header += ["train-split sequence acc.", "train time (s)"]
    lines = [_row(header), _row(["---"] + ["---:"] * (len(header) - 1))]
    for name, agent in report["template_selection"].items():
        s = agent["summary"]
        sym = s["symbolic"]
        cells = [name, _pct(sym.get("sequence_accuracy")), _pct(sym.get("execution_accuracy"))]
        if physics:
            phys = s["physics"]
            done = phys["status"] == "done"
            cells.append(_pct(phys["execution_accuracy"]) if done else "skipped")
        cells += [_pct(s["train_sequence_accuracy"]), f"{s['train_seconds']['mean']:.1f}"]
        lines.append(_row(cells))
    rnd = report["reference"]["random"]
    cells = ["random choice (expected)", f"{100 * rnd['sequence_accuracy']:.2f}"]
    cells += [f"{100 * rnd['execution_accuracy']:.2f}"] + ["—"] * (len(header) - 3)
    return [*lines, _row(cells)]


def _primitive_rows(report: dict[str, Any]) -> list[str]:
    header = [
        "agent",
        "test success (deterministic)",
        "test success (stochastic)",
        "train-split success",
        "invalid-action rate (test)",
        "steps per episode (test)",
        "train time (s)",
    ]
    lines = [_row(header), _row(["---"] + ["---:"] * (len(header) - 1))]
    for name, agent in report["primitives"]["agents"].items():
        s = agent["summary"]
        test = s["test"]
        cells = [name, _pct(test["success_rate"]), _pct(s["test_stochastic"]["success_rate"])]
        cells += [_pct(s["train_split"]["success_rate"]), _pct(test["invalid_rate"])]
        cells += [f"{test['mean_length']['mean']:.1f}", f"{s['train_seconds']['mean']:.1f}"]
        lines.append(_row(cells))
    for name, r in report["primitives"]["reference"].items():
        cells = [f"{name} policy", f"{100 * r['success_rate']:.2f}", "—", "—"]
        cells += [f"{100 * r['invalid_rate']:.2f}", f"{r['mean_length']:.1f}", "—"]
        lines.append(_row(cells))
    return lines


def markdown_table(report: dict[str, Any]) -> str:
    """The report as Markdown: template selection, then primitives, then notes."""
    ref = report["reference"]
    trials, seeds = report["eval"]["trials"], report["config"]["seeds"]
    physics = "physics" in report["eval"]["executions"]
    paper = ", ".join(f"{k} {v[0]:.2f} / {v[1]:.2f}" for k, v in ref["paper_table3"].items())
    lines = [
        "## RL baselines",
        "",
        f"Template selection ({TEMPLATE_ENV}): trained on the 9 prior tasks (symbolic), "
        f"evaluated on the 27 test tasks x {trials} trial(s), deterministic policy; mean ± std "
        f"over {seeds} seed(s), {report['config']['timesteps']} training steps per run.",
        "",
        *_template_rows(report, physics),
        "",
        f"Choosing by category: {100 * ref['category_baseline_sequence_accuracy']:.2f}% "
        f"sequence accuracy; the paper's Table 3 (knowledge-graph agents, sequence / "
        f"execution %): {paper}.",
    ]
    skipped = [
        a["summary"]["physics"]
        for a in report["template_selection"].values()
        if a["summary"].get("physics", {}).get("status") == "skipped"
    ]
    if skipped:
        lines += ["", f"Physics evaluation skipped: {skipped[0]['reason']}"]
    lines += [
        "",
        f"Primitives ({PRIMITIVE_ENV}): PPO on the symbolic state keys, trained on the 9 "
        f"priors, tested on the 27 test tasks x {trials} trial(s).",
        "",
        *_primitive_rows(report),
        "",
        f"Curves: {', '.join(report['plots'].values())}.",
        "",
    ]
    return "\n".join(lines)

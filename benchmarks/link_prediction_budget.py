"""Selection of the link-prediction training budgets on validation triples (never on test).

``skillkg bench link-prediction-budget`` (``python -m benchmarks.link_prediction_budget``)
trains every agent on the train triples of each selection split, seed by seed, with a generous
epoch cap (``--max-epochs``) and early stopping on the validation MRR (filtered with
train + valid, both sides, realistic ranks: the one evaluator), and selects:

1. the LINE-BFS pretraining budget (edge samples, ``--line-samples``): the smallest value whose
   validation MRR, averaged over the splits and seeds, is within ``--tolerance`` of the best
   value's (pretraining costs time; a larger budget must earn its keep);
2. each agent's epoch budget: the smallest multiple of ``--step`` epochs that is at least
   ``--margin`` times the latest best-validation epoch of the agent's runs (LINE-BFS: at the
   selected samples). Within that budget early stopping ends every selection run on its own,
   with room to spare, so the budget bounds the cost without choosing the model.

Only the train and validation triples are used: no test triple is scored. The report (every
run's validation curve and the selection) goes to ``results/link_prediction/budget.json``;
:data:`agents.kge.configs.SELECTION` records the selected defaults and the command.
"""

from __future__ import annotations

import dataclasses
import math
import statistics
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from benchmarks.link_prediction import AGENTS, IdSplit, agent_config, load_split, train_on_split

if TYPE_CHECKING:
    from agents.kge import KGEConfig

#: Selection splits by default: the two whose training is cheap (see the module docstring).
SPLITS: tuple[str, ...] = ("make-drink", "paper")
#: LINE-BFS pretraining budgets tried by default (edge samples).
LINE_SAMPLES: tuple[int, ...] = (250_000, 500_000, 1_000_000, 2_000_000)


def select_epochs(best_epochs: Sequence[int], margin: float, step: int, cap: int) -> int:
    """The smallest multiple of ``step`` at least ``margin`` x the latest best epoch.

    Args:
        best_epochs: The best-validation epoch of every selection run.
        margin: Room above the latest best epoch (>= 1).
        step: Granularity of the budget, epochs.
        cap: The selection runs' own epoch cap: the budget never exceeds it.

    Raises:
        ValueError: On no runs, a margin below 1 or a step below 1.
    """
    if not best_epochs:
        raise ValueError("no selection runs to choose an epoch budget from")
    if margin < 1 or step < 1:
        raise ValueError(f"margin must be >= 1 and step >= 1, got {margin} and {step}")
    return min(cap, step * math.ceil(margin * max(best_epochs) / step))


def select_line_samples(mean_mrr: dict[int, float], tolerance: float) -> int:
    """The smallest pretraining budget whose mean valid MRR is within ``tolerance`` of the best.

    Raises:
        ValueError: If nothing was tried.
    """
    if not mean_mrr:
        raise ValueError("no LINE-BFS pretraining budgets were tried")
    best = max(mean_mrr.values())
    return min(samples for samples, mrr in mean_mrr.items() if mrr >= best - tolerance)


def validation_run(agent: str, split: IdSplit, seed: int, config: KGEConfig) -> dict[str, object]:
    """Train one agent with one seed, early stopping on the validation MRR; no test scoring."""
    _, history = train_on_split(agent, split, seed, config)
    return {
        "agent": agent,
        "split": split.name,
        "seed": seed,
        "line_samples": config.line.samples if hasattr(config, "line") else None,
        "best_epoch": history.best_epoch,
        "best_valid_mrr": history.best_valid_mrr,
        "epochs_run": history.epochs_run,
        "stopped": history.stopped,
        "seconds": history.seconds,
        "curve": [[record.epoch, record.valid_mrr] for record in history.records],
    }


def _config(agent: str, max_epochs: int, samples: int | None) -> KGEConfig:
    config = agent_config(agent, max_epochs)
    if samples is not None:
        config = dataclasses.replace(config, line=dataclasses.replace(config.line, samples=samples))
    return config


def run_selection(
    splits: Sequence[str] = SPLITS,
    agents: Sequence[str] = AGENTS,
    seeds: int = 3,
    max_epochs: int = 1000,
    line_samples: Sequence[int] = LINE_SAMPLES,
    margin: float = 1.25,
    step: int = 50,
    tolerance: float = 0.002,
    data: Path | None = None,
    workers: int = 1,
    progress: Callable[[str], None] = print,
) -> dict[str, object]:
    """Run the selection and return its report (runs, per-agent budgets, the rules).

    Raises:
        ValueError: On no splits, agents or pretraining budgets, or fewer than one seed.
    """
    from benchmarks.common.machine import machine_info

    if not splits or not agents or seeds < 1 or ("line-bfs" in agents and not line_samples):
        raise ValueError("name at least one split, one agent, one seed and one --line-samples")
    loaded = [load_split("", data, make_drink=True) if name == "make-drink" else
              load_split(name, data) for name in splits]  # fmt: skip
    jobs = [
        (agent, split, seed, _config(agent, max_epochs, samples))
        for agent in agents
        for samples in (line_samples if agent == "line-bfs" else [None])
        for split in loaded
        for seed in range(seeds)
    ]
    progress(f"[link-prediction budget] {len(jobs)} validation runs on {workers} process(es)")
    if workers > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = [pool.submit(validation_run, *job) for job in jobs]
            runs = []
            for job, future in zip(jobs, futures, strict=True):
                runs.append(future.result())
                progress(f"[link-prediction budget] {job[1].name}: {job[0]} seed {job[2]} done")
    else:
        runs = []
        for job in jobs:
            progress(f"[link-prediction budget] {job[1].name}: {job[0]} seed {job[2]}")
            runs.append(validation_run(*job))
    selected: dict[str, dict[str, object]] = {}
    for agent in agents:
        mine = [run for run in runs if run["agent"] == agent]
        entry: dict[str, object] = {}
        if agent == "line-bfs":
            means = {
                int(s): statistics.fmean(
                    float(run["best_valid_mrr"]) for run in mine if run["line_samples"] == s
                )
                for s in line_samples
            }
            entry["line_samples"] = select_line_samples(means, tolerance)
            entry["mean_valid_mrr_by_line_samples"] = {str(k): v for k, v in means.items()}
            mine = [run for run in mine if run["line_samples"] == entry["line_samples"]]
        best_epochs = [int(run["best_epoch"]) for run in mine]
        entry["epochs"] = select_epochs(best_epochs, margin, step, max_epochs)
        entry["latest_best_epoch"] = max(best_epochs)
        entry["runs_at_the_cap"] = sum(run["stopped"] != "patience" for run in mine)
        selected[agent] = entry
    return {
        "benchmark": "link_prediction_budget",
        "splits": {
            s.name: {k: int(getattr(s, k).shape[0]) for k in ("train", "valid")} for s in loaded
        },
        "checksums": {s.name: {k: s.checksums[k] for k in ("train", "valid")} for s in loaded},
        "seeds": seeds,
        "max_epochs": max_epochs,
        "rules": {
            "line_samples": f"the smallest value whose validation MRR (mean over splits and "
            f"seeds) is within {tolerance} of the best value's",
            "epochs": f"the smallest multiple of {step} epochs >= {margin} x the latest "
            "best-validation epoch over the agent's runs (capped at max_epochs)",
            "data": "train and validation triples only; no test triple is scored",
        },
        "selected": selected,
        "machine": machine_info(),
        "runs": runs,
    }


def markdown(report: dict[str, object]) -> str:
    """The selected budgets with the evidence, as a Markdown table."""
    lines = [
        f"Link-prediction budgets selected on the validation triples of "
        f"{', '.join(report['splits'])} ({report['seeds']} seeds each, at most "  # type: ignore[arg-type]
        f"{report['max_epochs']} epochs, early stopping on valid MRR).",
        "",
        "| agent | latest best epoch | epoch budget | runs not stopped by patience | "
        "LINE-BFS samples |",
        "|---|---:|---:|---:|---:|",
    ]
    for agent, entry in report["selected"].items():  # type: ignore[union-attr]
        samples = entry.get("line_samples")
        lines.append(
            f"| {agent} | {entry['latest_best_epoch']} | {entry['epochs']} | "
            f"{entry['runs_at_the_cap']} | {'—' if samples is None else f'{samples:,}'} |"
        )
    for agent, entry in report["selected"].items():  # type: ignore[union-attr]
        means = entry.get("mean_valid_mrr_by_line_samples")
        if means:
            cells = ", ".join(f"{int(k):,}: {v:.4f}" for k, v in means.items())
            lines += ["", f"{agent}: mean validation MRR by pretraining samples: {cells}."]
    rules = report["rules"]
    lines += ["", *(f"- {key}: {text}" for key, text in rules.items())]  # type: ignore[union-attr]
    return "\n".join(lines) + "\n"


def command(
    splits: Annotated[
        str, typer.Option(help="Comma-separated selection splits (make-drink, paper, clean).")
    ] = ",".join(SPLITS),
    agents: Annotated[str, typer.Option(help="Comma-separated agent names.")] = ",".join(AGENTS),
    seeds: Annotated[int, typer.Option(min=1, help="Seeds per agent and split.")] = 3,
    max_epochs: Annotated[int, typer.Option(min=1, help="Epoch cap of the selection runs.")] = 1000,
    line_samples: Annotated[
        str, typer.Option(help="Comma-separated LINE-BFS pretraining budgets (edge samples).")
    ] = ",".join(str(s) for s in LINE_SAMPLES),
    margin: Annotated[float, typer.Option(min=1.0, help="Budget / latest best epoch.")] = 1.25,
    step: Annotated[int, typer.Option(min=1, help="Granularity of the epoch budget.")] = 50,
    tolerance: Annotated[
        float, typer.Option(min=0.0, help="Validation MRR a cheaper pretraining may give up.")
    ] = 0.002,
    data: Annotated[Path | None, typer.Option(help="SkillKG data root.")] = None,
    workers: Annotated[int, typer.Option(min=1, help="Processes (one per core).")] = 1,
    out: Annotated[
        Path | None,
        typer.Option(help="JSON report (a .md table beside); default: a new run under runs/."),
    ] = None,
) -> None:
    """Select the link-prediction epoch and pretraining budgets on validation triples."""
    from benchmarks.common.cli import fail, names, run_or_exit
    from benchmarks.common.report import write_report
    from benchmarks.common.runs import default_out

    try:
        samples = [int(value) for value in names(line_samples, "--line-samples")]
    except ValueError:
        raise fail(f"--line-samples takes whole numbers, got {line_samples!r}") from None
    report = run_or_exit(run_selection, names(splits, "--splits"), names(agents, "--agents"),
                         seeds, max_epochs, samples, margin, step, tolerance, data, workers,
                         typer.echo)  # fmt: skip
    table = markdown(report)
    typer.echo(table)
    for path in write_report(report, default_out(out, "link-prediction-budget", "budget.json"),
                             markdown=table):  # fmt: skip
        typer.echo(f"wrote {path}")


def main() -> None:
    """``python -m benchmarks.link_prediction_budget``: ``skillkg bench link-prediction-budget``."""
    typer.run(command)


if __name__ == "__main__":
    main()

"""Link-prediction benchmark (the paper's Table 2, measured honestly).

Every agent is trained on the train split within its epoch budget, with early stopping on the
validation MRR (filtered with train + valid), and evaluated once on the test split, filtered
with train + valid + test, on both sides, with realistic 1-based ranks; raw ranks are reported
too. The test split is never used for model selection. Budgets are epochs (selected on
validation: :mod:`benchmarks.link_prediction_budget`), never seconds, and every run trains and
evaluates on one thread, so a seed's figures depend neither on the machine's speed nor on the
number of worker processes (bit for bit where the math library takes the same code path; see
:mod:`agents.kge.training`); the report says how each budget and hyperparameter was selected
and whether the wall-clock safety net (``max_seconds``) fired in any run.

Run ``skillkg bench link-prediction --split paper --agents transe,distmult --seeds 3``
(``python -m benchmarks.link_prediction`` is the same command).
"""

from __future__ import annotations

import dataclasses
import hashlib
import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from benchmarks.link_prediction_report import PAPER_TABLE2, markdown_table, plot, write_report

if TYPE_CHECKING:
    import pandas as pd
    import torch

    from agents.kge import History, KGEConfig

__all__ = [
    "AGENTS",
    "PAPER_TABLE2",
    "IdSplit",
    "agent_config",
    "aggregate",
    "command",
    "index_split",
    "load_split",
    "markdown_table",
    "plot",
    "run_agent",
    "run_benchmark",
    "train_on_split",
    "write_report",
]

METRIC_KEYS: tuple[str, ...] = ("mrr", "hits_at_1", "hits_at_3", "hits_at_10", "mr")


@dataclass(frozen=True)
class IdSplit:
    """A split mapped to integer ids.

    Attributes:
        name: ``paper``, ``clean``, ``make-drink`` or a path.
        entities: Entity names (id = position).
        relations: Relation names (id = position).
        train, valid, test: ``[n, 3]`` long tensors of unique ``(h, r, t)`` ids.
        checksums: SHA-256 of each split's sorted unique triples (by name).
        unseen: Valid/test triples with an entity that no train triple mentions.
    """

    name: str
    entities: tuple[str, ...]
    relations: tuple[str, ...]
    train: torch.Tensor
    valid: torch.Tensor
    test: torch.Tensor
    checksums: dict[str, str]
    unseen: dict[str, int]


def _unique_names(frame: pd.DataFrame) -> list[tuple[str, str, str]]:
    rows = zip(
        frame["head"].astype(str),
        frame["relation"].astype(str),
        frame["tail"].astype(str),
        strict=True,
    )
    return sorted(set(rows))


def index_split(name: str, train: pd.DataFrame, valid: pd.DataFrame, test: pd.DataFrame) -> IdSplit:
    """Map the unique triples of three frames to ids (entities and relations in sorted order).

    Raises:
        ValueError: If a split is empty.
    """
    named = {
        "train": _unique_names(train),
        "valid": _unique_names(valid),
        "test": _unique_names(test),
    }
    for split, rows in named.items():
        if not rows:
            raise ValueError(f"split {name!r}: the {split} split is empty")
    entities = sorted({e for rows in named.values() for h, _, t in rows for e in (h, t)})
    relations = sorted({r for rows in named.values() for _, r, _ in rows})
    eid = {e: i for i, e in enumerate(entities)}
    rid = {r: i for i, r in enumerate(relations)}
    import torch

    tensors = {
        split: torch.tensor([[eid[h], rid[r], eid[t]] for h, r, t in rows], dtype=torch.long)
        for split, rows in named.items()
    }
    seen = {e for h, _, t in named["train"] for e in (h, t)}
    unseen = {
        split: sum(1 for h, _, t in named[split] if h not in seen or t not in seen)
        for split in ("valid", "test")
    }
    checksums = {
        split: hashlib.sha256("".join(f"{h}\t{r}\t{t}\n" for h, r, t in rows).encode()).hexdigest()
        for split, rows in named.items()
    }
    return IdSplit(name, tuple(entities), tuple(relations), tensors["train"], tensors["valid"],
                   tensors["test"], checksums, unseen)  # fmt: skip


def load_split(
    split: str,
    data: Path | None = None,
    make_drink: bool = False,
    seed: int = 0,
    catalogue: Path | None = None,
) -> IdSplit:
    """Load ``paper``, ``clean`` or a split-layout ``PATH`` (or the make-drink KB) as ids.

    ``catalogue``: the make-drink catalogue of the make-drink split (default: packaged).
    """
    if make_drink:
        return index_split("make-drink", *make_drink_frames(seed, catalogue))
    from kg.datasets import load_named_split

    frames = load_named_split(split, data)
    return index_split(split, frames.train, frames.valid, frames.test)


def make_drink_frames(
    seed: int = 0, catalogue: Path | None = None
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """A leakage-free split of the make-drink knowledge base's triples (of ``catalogue``)."""
    import pandas as pd

    from kg.datasets import SkillKGData, make_clean_split
    from kg.makedrink import build_make_drink_kb, default_path, load_catalogue
    from kg.store.export import triples_frame

    kb = build_make_drink_kb(load_catalogue(catalogue))
    frame = triples_frame(kb)
    names = tuple(e.name for e in kb.entities())
    relations = tuple(sorted(set(frame["relation"].astype(str))))
    frame = frame.assign(
        relation=pd.Categorical(frame["relation"].astype(str), categories=relations)
    )
    data = SkillKGData(layout="meta", path=catalogue or default_path(), entities=names,
                       relations=relations, descriptions={}, triples={"all": frame},
                       notes=())  # fmt: skip
    split = make_clean_split(data, seed=seed)
    return split.train, split.valid, split.test


#: Agents of a full run, in table order.
AGENTS: tuple[str, ...] = ("transe", "distmult", "line-bfs", "rgcn")


def agent_config(agent: str, epochs: int | None = None) -> KGEConfig:
    """The agent's default config (its selected budgets), or with another epoch budget.

    Raises:
        ValueError: On an unknown agent or a budget below one epoch.
    """
    from agents.kge import CONFIGS

    if agent not in CONFIGS:
        raise ValueError(f"unknown link-prediction agent {agent!r}; known: {', '.join(CONFIGS)}")
    config = CONFIGS[agent]()
    return config if epochs is None else dataclasses.replace(config, epochs=epochs)


def train_on_split(
    agent: str, split: IdSplit, seed: int, config: KGEConfig
) -> tuple[torch.nn.Module, History]:
    """Train one agent on the train triples, early stopping on the valid MRR, on one thread.

    The validation MRR is the reported protocol: filtered with train + valid, both sides,
    realistic ranks (:meth:`kg.evaluation.ranking.RankingEvaluator.mrr`).
    """
    import torch

    from agents.kge import train_kge
    from kg.evaluation.ranking import RankingEvaluator

    torch.set_num_threads(1)  # the same arithmetic in one process or many
    n, r = len(split.entities), len(split.relations)
    validation = RankingEvaluator(split.valid, n, torch.cat([split.train, split.valid]),
                                  num_relations=r)  # fmt: skip
    return train_kge(agent, split.train, n, r, config, validation.mrr, seed=seed)


def run_agent(
    agent: str, split: IdSplit, seed: int, config: KGEConfig | None = None
) -> dict[str, object]:
    """Train one agent with one seed and evaluate it on the test split (on one thread)."""
    import torch

    from kg.evaluation.ranking import evaluate

    config = config if config is not None else agent_config(agent)
    begin = time.perf_counter()
    model, history = train_on_split(agent, split, seed, config)
    train_seconds = time.perf_counter() - begin
    known_test = torch.cat([split.train, split.valid, split.test])
    result = evaluate(model, split.test, len(split.entities), known_test,
                      num_relations=len(split.relations))  # fmt: skip
    return {
        "agent": agent,
        "seed": seed,
        "train_seconds": train_seconds,
        "epochs_run": history.epochs_run,
        "best_epoch": history.best_epoch,
        "stopped": history.stopped,
        "filtered": {side: result.metrics(side=side) for side in ("both", "head", "tail")},
        "raw": {
            side: result.metrics(side=side, setting="raw") for side in ("both", "head", "tail")
        },
        "per_relation": {
            split.relations[rel]: values for rel, values in result.per_relation().items()
        },
        "history": history.as_dict(),
    }


def aggregate(runs: Sequence[dict[str, object]]) -> dict[str, dict[str, float]]:
    """Mean and standard deviation over seeds of every metric (filtered and raw, both sides).

    Metrics use the sample std (``statistics.stdev``); the training cost (``train_seconds``,
    ``epochs_run``) the population std.
    """
    summary: dict[str, dict[str, float]] = {}
    for setting in ("filtered", "raw"):
        for key in METRIC_KEYS:
            values = [float(run[setting]["both"][key]) for run in runs]  # type: ignore[index]
            summary[f"{setting}/{key}"] = {
                "mean": statistics.fmean(values),
                "std": statistics.stdev(values) if len(values) > 1 else 0.0,
            }
    for key in ("train_seconds", "epochs_run"):
        values = [float(run[key]) for run in runs if key in run]  # type: ignore[arg-type]
        if values:
            summary[key] = {"mean": statistics.fmean(values), "std": statistics.pstdev(values)}
    return summary


def _budget(agent: str, config: KGEConfig, runs: Sequence[dict[str, object]]) -> dict[str, object]:
    """The agent's budgets, how they were selected, and how its runs ended."""
    from agents.kge.configs import SELECTION

    stops = [str(run["stopped"]) for run in runs]
    return {
        "epochs": config.epochs,
        "eval_every": config.eval_every,
        "patience": config.patience,
        "max_seconds": config.max_seconds,
        **({"line_samples": config.line.samples} if hasattr(config, "line") else {}),
        "stopped": {reason: stops.count(reason) for reason in sorted(set(stops))},
        "safety_net_fired": stops.count("time"),
        "selection": SELECTION.get(agent, SELECTION["*"]),
    }


def run_benchmark(
    split: str = "paper",
    agents: Sequence[str] = AGENTS,
    seeds: int = 3,
    data: Path | None = None,
    make_drink: bool = False,
    progress: Callable[[str], None] = print,
    workers: int = 1,
    epochs: int | None = None,
    catalogue: Path | None = None,
) -> dict[str, object]:
    """Run every agent over ``seeds`` seeds and return the report.

    With ``workers > 1`` the (agent, seed) runs go to that many processes (give one worker per
    core); the figures are the same as with one. ``epochs`` overrides every agent's epoch
    budget (the report then says so). ``catalogue``: the make-drink catalogue of the
    make-drink split (the report names it, path and SHA-256).
    """
    from agents.kge.configs import SELECTION
    from benchmarks.common.machine import machine_info

    if seeds < 1:
        raise ValueError(f"seeds must be >= 1, got {seeds}")
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    configs = {agent: agent_config(agent, epochs) for agent in agents}
    ids = load_split(split, data, make_drink, catalogue=catalogue)
    report: dict[str, object] = {
        "benchmark": "link_prediction",
        "split": ids.name,
        "entities": len(ids.entities),
        "relations": len(ids.relations),
        "triples": {k: int(getattr(ids, k).shape[0]) for k in ("train", "valid", "test")},
        "checksums": ids.checksums,
        "unseen_entity_triples": ids.unseen,
        "protocol": "filtered (train+valid+test), both sides, realistic ranks, 1-based; "
        "model selection on valid MRR (filtered with train+valid)",
        "budgets": "epochs (early stopping on valid MRR within an epoch budget), one thread; "
        "the wall-clock max_seconds is a safety net"
        + ("" if epochs is None else f"; epoch budget overridden to {epochs} (--epochs)"),
        "hyperparameters": SELECTION["hyperparameters"],
        "machine": machine_info(),
        "agents": {},
    }
    if make_drink:
        from benchmarks.common.catalogue import describe

        report["catalogue"] = describe(catalogue)
    jobs = [(agent, seed) for agent in agents for seed in range(seeds)]
    if workers > 1:
        from concurrent.futures import ProcessPoolExecutor

        progress(f"[link prediction] {ids.name}: {len(jobs)} runs on {workers} processes")
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = [pool.submit(run_agent, a, ids, seed, configs[a]) for a, seed in jobs]
            results = []
            for (agent, seed), future in zip(jobs, futures, strict=True):
                results.append(future.result())
                progress(f"[link prediction] {ids.name}: {agent} seed {seed} done")
    else:
        results = []
        for agent, seed in jobs:
            progress(f"[link prediction] {ids.name}: {agent} seed {seed}")
            results.append(run_agent(agent, ids, seed, configs[agent]))
    for agent in agents:
        runs = [r for (name, _), r in zip(jobs, results, strict=True) if name == agent]
        report["agents"][agent] = {  # type: ignore[index]
            "summary": aggregate(runs),
            "config": dataclasses.asdict(configs[agent]),
            "budget": _budget(agent, configs[agent], runs),
            "runs": runs,
        }
    return report


def command(
    split: Annotated[
        str, typer.Option(help="paper, clean, or a split-layout directory.")
    ] = "paper",
    agents: Annotated[str, typer.Option(help="Comma-separated agent names.")] = ",".join(AGENTS),
    seeds: Annotated[int, typer.Option(min=1, help="Seeds per agent.")] = 3,
    data: Annotated[Path | None, typer.Option(help="SkillKG data root.")] = None,
    make_drink: Annotated[
        bool, typer.Option("--make-drink", help="Use the make-drink KB's triples.")
    ] = False,
    workers: Annotated[
        int, typer.Option(min=1, help="Processes (one per core); the figures do not change.")
    ] = 1,
    epochs: Annotated[
        int | None,
        typer.Option(min=1, help="Override every agent's epoch budget (default: the selected)."),
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option(help="JSON report (.md, .png beside); default: a new run under runs/."),
    ] = None,
    catalogue: Annotated[
        Path | None,
        typer.Option(
            "--catalogue",
            help="A make-drink catalogue TOML for the make-drink split (implies --make-drink).",
        ),
    ] = None,
) -> None:
    """Train each agent per seed, select on valid MRR, report filtered test metrics."""
    from benchmarks.common.catalogue import load_or_exit
    from benchmarks.common.cli import names, run_or_exit
    from benchmarks.common.runs import default_out

    chosen = names(agents, "--agents", AGENTS, "agent")
    if catalogue is not None:
        load_or_exit(catalogue)  # the loader's error, exit code 2, before any training
        make_drink = True
    report = run_or_exit(run_benchmark, split, chosen, seeds, data, make_drink, typer.echo,
                         workers, epochs, catalogue)  # fmt: skip
    typer.echo(markdown_table(report))
    for path in write_report(report, default_out(out, "link-prediction", "link_prediction.json")):
        typer.echo(f"wrote {path}")


def main() -> None:
    """``python -m benchmarks.link_prediction``: the same as ``skillkg bench link-prediction``."""
    typer.run(command)


if __name__ == "__main__":
    main()

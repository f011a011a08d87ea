"""Entity-alignment benchmark: string similarity, LINE-BFS distance and their combination.

``skillkg bench alignment --out results/alignment/alignment.json`` runs, for each seed,

* the **synthetic two-view benchmark** (:mod:`kg.update.alignment.synthetic`: SkillKG-meta
  split into two overlapping views, view B renamed with WordNet synonyms and variants, seeds
  merged): selection on its ``valid`` split, numbers on its ``test`` split;
* the **hand-checked gold set** (:mod:`kg.update.alignment.gold`): selection on its ``dev``
  rows, numbers on its ``test`` rows.

Selected on validation data only, per seed: the LINE-BFS depth (``--depths``, by Hits@1), the
combination's string weight (:data:`WEIGHTS`, by Hits@1) and each method's threshold (by F1).
Reported on the held-out part: Hits@1, Hits@10, MRR of the counterpart's rank, and precision,
recall and F1 of the threshold rule at the selected threshold, plus the whole curve (its
maximum is shown as an oracle, never used as a result). Mean +- std over seeds; string
similarity has no randomness on the gold set, so its std there is 0.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

if TYPE_CHECKING:
    from kg.update.alignment.scorers import Scores
    from kg.update.alignment.task import AlignmentTask

#: String weights of the combination tried on validation data.
WEIGHTS: tuple[float, ...] = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)
#: LINE-BFS depths tried on validation data.
DEPTHS: tuple[int, ...] = (1, 2)
#: LINE-BFS settings besides the depth: chosen on the synthetic valid split of seed 0 among
#: dim 128 / 256 and 1M / 2M / 3M samples (Hits@1 0.339 at dim 128, 1M; 0.413 at dim 256, 2M).
LINE_BFS: dict[str, int] = {"dim": 256, "samples": 2_000_000}
#: The methods, in table order.
METHODS: tuple[str, ...] = ("string", "line-bfs", "combined")
#: Goals of issue 14: Hits@1 margin on the synthetic benchmark, F1 on the gold set.
GOAL_MARGIN = 0.10
GOAL_GOLD_F1 = 0.80
RANK_KEYS = ("hits_at_1", "hits_at_10", "mrr")
DECISION_KEYS = ("precision", "recall", "f1", "threshold")


def _summary(values: Sequence[float]) -> dict[str, Any]:
    values = [float(v) for v in values]
    std = statistics.stdev(values) if len(values) > 1 else 0.0
    return {"mean": statistics.fmean(values), "std": std, "values": values}


def _evaluate_pair(
    valid: AlignmentTask, test: AlignmentTask, valid_scores: Scores, test_scores: Scores
) -> dict[str, Any]:
    """Threshold from valid F1, then test rank metrics and the test decision at it."""
    from kg.update.alignment.evaluate import (
        curve_table,
        decide,
        rank_metrics,
        select_threshold,
        threshold_curve,
    )

    chosen = select_threshold(threshold_curve(valid_scores.similarity, valid.target_index()))
    targets = test.target_index()
    ranks = rank_metrics(test_scores.similarity, targets)
    decision = decide(test_scores.similarity, targets, chosen.threshold)
    curve = threshold_curve(test_scores.similarity, targets)
    return {
        **{k: ranks[k] for k in RANK_KEYS},
        "precision": decision.precision,
        "recall": decision.recall,
        "f1": decision.f1,
        "threshold": chosen.threshold,
        "valid_f1": chosen.f1,
        "oracle_f1": max(d.f1 for d in curve),
        "curve": curve_table(curve),
    }


def _one_split(
    valid: AlignmentTask,
    test: AlignmentTask,
    seed: int,
    depths: Sequence[int],
    line_bfs: dict[str, Any],
) -> dict[str, Any]:
    """Every method on one (valid, test) pair of tasks sharing a graph; selection on valid."""
    from kg.embedding.line_bfs import LineBFSConfig
    from kg.update.alignment.evaluate import rank_metrics
    from kg.update.alignment.scorers import combine, fit_embedding, line_bfs_scores, string_scores

    out: dict[str, Any] = {}
    s_valid, s_test = string_scores(valid), string_scores(test)
    out["string"] = _evaluate_pair(valid, test, s_valid, s_test)
    best = None
    for depth in depths:
        config = LineBFSConfig(**(line_bfs | {"depth": depth}))
        begin = time.perf_counter()
        emb = fit_embedding(valid.triples, config, seed)
        e_valid = line_bfs_scores(valid, missing="zero", embedding=emb)
        hits = rank_metrics(e_valid.similarity, valid.target_index())["hits_at_1"]
        if best is None or hits > best[0]:
            e_test = line_bfs_scores(test, missing="zero", embedding=emb)
            best = (hits, depth, e_valid, e_test, time.perf_counter() - begin)
    assert best is not None
    _, depth, e_valid, e_test, seconds = best
    out["line-bfs"] = _evaluate_pair(valid, test, e_valid, e_test) | {
        "depth": depth,
        "fit_s": seconds,
        "no_embedding_test": e_test.stats["no_embedding"],
    }
    weight = max(
        WEIGHTS,
        key=lambda w: rank_metrics(combine(s_valid, e_valid, w).similarity, valid.target_index())[
            "hits_at_1"
        ],
    )
    out["combined"] = _evaluate_pair(
        valid, test, combine(s_valid, e_valid, weight), combine(s_test, e_test, weight)
    ) | {"depth": depth, "weight": weight}
    return out


def _aggregate(per_seed: list[dict[str, Any]]) -> dict[str, Any]:
    methods: dict[str, Any] = {}
    for method in METHODS:
        rows = [run[method] for run in per_seed]
        entry = {k: _summary([r[k] for r in rows]) for k in (*RANK_KEYS, *DECISION_KEYS)}
        entry["oracle_f1"] = _summary([r["oracle_f1"] for r in rows])
        entry["valid_f1"] = _summary([r["valid_f1"] for r in rows])
        for extra in ("depth", "weight"):
            if extra in rows[0]:
                entry[extra] = [r[extra] for r in rows]
        entry["curve_seed0"] = rows[0]["curve"]
        methods[method] = entry
    return methods


def _skillkg(
    data: Path | None,
) -> tuple[list[tuple[str, str, str]], list[tuple[str, str, str]], set[str], str]:
    from kg.datasets import load_skillkg
    from kg.sparql_server.dataset import construction_dir, read_names, read_triples

    loaded = load_skillkg(data, variant="meta")
    kb = loaded.to_knowledge_base()
    triples = [(t.head, t.relation, t.tail) for t in kb.triples()]
    root = construction_dir(Path(loaded.path).parent)
    external = read_triples(root / "first_search" / "db_triple_list.txt")[0]
    second = root / "second_search" / "db_triple_list2.txt"
    if second.is_file():
        external += read_triples(second)[0]
    missed = set(read_names(root / "first_search" / "obj_not_in_wiki.txt"))
    return triples, external, missed, str(loaded.path)


def run(
    seeds: int = 3,
    data: Path | None = None,
    depths: Sequence[int] = DEPTHS,
    line_bfs: dict[str, Any] | None = None,
    synthetic: dict[str, float] | None = None,
    progress: Callable[[str], None] = lambda _: None,
) -> dict[str, Any]:
    """Runs both alignment benchmarks and returns the report (see the module docstring).

    Args:
        seeds: Seeds ``0 .. seeds-1`` (views, splits and LINE-BFS).
        data: SkillKG data root (default ``$SKILLKG_DATA``).
        depths: LINE-BFS depths to select from on validation data.
        line_bfs: Other :class:`~kg.embedding.line_bfs.LineBFSConfig` fields (e.g. a smaller
            ``samples`` for a quick run).
        synthetic: :class:`~kg.update.alignment.synthetic.SyntheticConfig` fields.
        progress: Receives one line per finished step.
    """
    import torch

    from benchmarks.common.machine import machine_info
    from kg.update.alignment.gold import gold_task, load_gold
    from kg.update.alignment.synthetic import SyntheticConfig, two_views

    if seeds < 1:
        raise ValueError(f"seeds must be >= 1, got {seeds}")
    if not depths or any(d < 1 for d in depths):
        raise ValueError(f"depths must be positive, got {list(depths)}")
    torch.set_num_threads(1)
    line_bfs = LINE_BFS | dict(line_bfs or {})
    syn_config = SyntheticConfig(**(synthetic or {}))
    begin = time.perf_counter()
    triples, external, missed, path = _skillkg(data)
    gold = load_gold()
    dev = gold_task(triples, external, missed, gold, "dev")
    test = gold_task(triples, external, missed, gold, "test")
    syn_runs, gold_runs, views = [], [], []
    for seed in range(seeds):
        tv = two_views(triples, seed, syn_config)
        views.append(tv.stats | {"renamed": tv.renamed})
        syn_runs.append(_one_split(tv.valid, tv.test, seed, depths, line_bfs))
        progress(f"seed {seed}: synthetic done ({time.perf_counter() - begin:.0f} s)")
        gold_runs.append(_one_split(dev, test, seed, depths, line_bfs))
        progress(f"seed {seed}: gold done ({time.perf_counter() - begin:.0f} s)")
    syn, gold_methods = _aggregate(syn_runs), _aggregate(gold_runs)
    margins = {
        m: _summary([a[m]["hits_at_1"] - a["string"]["hits_at_1"] for a in syn_runs])
        for m in ("line-bfs", "combined")
    }
    # the method of the gold goal (and of fusion's defaults) is chosen by its dev F1
    best_gold = max(METHODS, key=lambda m: gold_methods[m]["valid_f1"]["mean"])
    chosen = gold_methods[best_gold]
    return {
        "benchmark": "alignment",
        "seeds": list(range(seeds)),
        "data": path,
        "machine": machine_info(),
        "seconds": time.perf_counter() - begin,
        "line_bfs": line_bfs | {"depths": list(depths)},
        "synthetic": {
            "config": syn_config.__dict__,
            "views": views,
            "methods": syn,
        },
        "gold": {
            "pairs": len(gold),
            "dev": {
                "queries": len(dev.queries),
                "with_counterpart": sum(t is not None for t in dev.targets),
            },
            "test": {
                "queries": len(test.queries),
                "with_counterpart": sum(t is not None for t in test.targets),
            },
            "candidates": len(test.candidates),
            "methods": gold_methods,
        },
        "goals": {
            "synthetic_hits_at_1_margin": {
                "goal": GOAL_MARGIN,
                "line-bfs": margins["line-bfs"],
                "combined": margins["combined"],
                "met_line_bfs": margins["line-bfs"]["mean"] >= GOAL_MARGIN,
                "met_combined": margins["combined"]["mean"] >= GOAL_MARGIN,
            },
            "gold_f1": {
                "goal": GOAL_GOLD_F1,
                "best_method": best_gold,
                "selected_by": "mean dev F1",
                "f1": gold_methods[best_gold]["f1"],
                "met": gold_methods[best_gold]["f1"]["mean"] >= GOAL_GOLD_F1,
            },
        },
        "fusion_defaults": {
            "method": best_gold,
            "threshold": round(chosen["threshold"]["mean"], 2),
            "weight": statistics.mode(chosen["weight"]) if "weight" in chosen else None,
            "depth": statistics.mode(chosen["depth"]) if "depth" in chosen else None,
            "selected_on": "gold dev rows (method by dev F1, then its selections)",
        },
    }


def command(
    seeds: Annotated[int, typer.Option(min=1, help="Seeds (views, splits, LINE-BFS).")] = 3,
    data: Annotated[Path | None, typer.Option(help="SkillKG data root.")] = None,
    depths: Annotated[
        str, typer.Option(help="LINE-BFS depths to select from on validation data.")
    ] = "1,2",
    samples: Annotated[int, typer.Option(min=1, help="LINE-BFS edge samples per fit.")] = 2_000_000,
    dim: Annotated[int, typer.Option(min=2, help="LINE-BFS embedding size.")] = 256,
    out: Annotated[
        Path | None,
        typer.Option(help="JSON report (.md and .png beside); default: print only."),
    ] = None,
) -> None:
    """Align SkillKG names: synthetic two views and the hand-checked gold set (3 methods)."""
    from benchmarks.alignment_report import markdown, plot
    from benchmarks.common.cli import fail, names, run_or_exit
    from benchmarks.common.report import write_report

    try:
        chosen = tuple(int(d) for d in names(depths, "--depths"))
    except ValueError as e:
        raise fail(f"--depths takes comma-separated integers, got {depths!r}") from e
    report = run_or_exit(
        run, seeds, data, chosen, {"samples": samples, "dim": dim}, None, progress=typer.echo
    )
    report["command"] = (
        f"skillkg bench alignment --seeds {seeds} --depths {depths} --samples {samples} "
        f"--dim {dim}" + (f" --out {out}" if out else "")
    )
    table = markdown(report)
    typer.echo(table)
    if out is not None:
        for path in write_report(report, out, markdown=table, plot=lambda p: plot(report, p)):
            typer.echo(f"wrote {path}")


if __name__ == "__main__":
    typer.run(command)

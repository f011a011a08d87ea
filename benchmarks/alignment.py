"""Entity-alignment benchmark: string, LINE-BFS, their mix, and the knowledge aligner.

``skillkg bench alignment --out results/alignment/alignment.json`` runs, for each seed,

* the **synthetic two-view benchmark** (:mod:`kg.update.alignment.synthetic`: SkillKG-meta
  split into two overlapping views, view B renamed with WordNet synonyms and variants, seeds
  merged): selection on its ``valid`` split, numbers on its ``test`` split;
* the **hand-checked gold set** (:mod:`kg.update.alignment.gold`): selection on its ``dev``
  rows, numbers on its ``test`` rows.

Selected on validation data only, per seed: the LINE-BFS depth (``--depths``, by Hits@1), the
combination's string weight (:data:`WEIGHTS`, by Hits@1), each method's threshold (by F1) and,
for the knowledge aligner (:mod:`kg.update.alignment.knowledge`), its weights (a conditional
logit fitted on the validation queries), its L2 strength and threshold (5-fold
cross-validation over validation queries: lowest out-of-fold loss, then the best out-of-fold
F1) and whether it weighs LINE-BFS (only if that lowers the out-of-fold loss).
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
    from kg.update.alignment.lexical import NameReader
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
METHODS: tuple[str, ...] = ("string", "line-bfs", "combined", "knowledge")
#: What ``quick=True`` (the leaderboard's ``--quick``) changes: one seed, one depth, a small
#: LINE-BFS (a smoke test of every part, not a result).
QUICK: dict[str, Any] = {"seeds": 1, "depths": (1,), "line_bfs": {"dim": 64, "samples": 200_000}}
#: Goals of issue 14: Hits@1 margin on the synthetic benchmark, F1 on the gold set.
GOAL_MARGIN = 0.10
GOAL_GOLD_F1 = 0.80
RANK_KEYS = ("hits_at_1", "hits_at_10", "mrr")
DECISION_KEYS = ("precision", "recall", "f1", "threshold")
#: The same on the validation part (in-sample for the threshold; the knowledge aligner's are
#: out-of-fold: each validation query scored by a model fitted without it).
VALID_KEYS = ("valid_precision", "valid_recall", "valid_f1", "valid_hits_at_1")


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

    valid_targets = valid.target_index()
    chosen = select_threshold(threshold_curve(valid_scores.similarity, valid_targets))
    valid_hits = rank_metrics(valid_scores.similarity, valid_targets)["hits_at_1"]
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
        "valid_precision": chosen.precision,
        "valid_recall": chosen.recall,
        "valid_f1": chosen.f1,
        "valid_hits_at_1": valid_hits,
        "oracle_f1": max(d.f1 for d in curve),
        "curve": curve_table(curve),
    }


def _knowledge(
    valid: AlignmentTask,
    test: AlignmentTask,
    seed: int,
    e_valid: Scores,
    e_test: Scores,
    reader: NameReader,
) -> dict[str, Any]:
    """The knowledge aligner: fitted and selected on ``valid`` (cross-validated), scored on test."""
    from kg.update.alignment.knowledge import (
        FEATURES,
        feature_matrices,
        knowledge_scores,
        select_model,
    )
    from kg.update.alignment.scorers import Scores

    begin = time.perf_counter()
    f_valid = feature_matrices(valid, reader, e_valid)
    f_test = feature_matrices(test, reader, e_test)
    present = [f for f in FEATURES if f in f_valid and f_valid[f].any()]  # e.g. no descriptions
    options = {
        use: select_model(valid, f_valid, [f for f in present if use or f != "line-bfs"], seed=seed)
        for use in (False, True)
    }
    loss = {use: sel.cv[f"{sel.model.l2:g}"]["loss"] for use, sel in options.items()}
    chosen = options[loss[True] < loss[False]]
    assert chosen.out_of_fold is not None
    oof = Scores("knowledge", chosen.out_of_fold)
    scores = knowledge_scores(test, chosen.model, f_test)
    return _evaluate_pair(valid, test, oof, scores) | {
        "model": chosen.model.as_dict(),
        "line_bfs_used": chosen.model.uses_line_bfs,
        "cv": {"with_line_bfs": options[True].cv, "without_line_bfs": options[False].cv},
        "fit_s": time.perf_counter() - begin,
    }


def _one_split(
    valid: AlignmentTask,
    test: AlignmentTask,
    seed: int,
    depths: Sequence[int],
    line_bfs: dict[str, Any],
    reader: NameReader,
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
    out["knowledge"] = _knowledge(valid, test, seed, e_valid, e_test, reader) | {"depth": depth}
    return out


def _aggregate(per_seed: list[dict[str, Any]]) -> dict[str, Any]:
    methods: dict[str, Any] = {}
    for method in METHODS:
        rows = [run[method] for run in per_seed]
        entry = {k: _summary([r[k] for r in rows]) for k in (*RANK_KEYS, *DECISION_KEYS)}
        entry["oracle_f1"] = _summary([r["oracle_f1"] for r in rows])
        for key in VALID_KEYS:
            entry[key] = _summary([r[key] for r in rows])
        for extra in ("depth", "weight", "model", "line_bfs_used", "cv"):
            if extra in rows[0]:
                entry[extra if extra != "model" else "models"] = [r[extra] for r in rows]
        entry["curve_seed0"] = rows[0]["curve"]
        methods[method] = entry
    return methods


def run(
    seeds: int = 3,
    data: Path | None = None,
    depths: Sequence[int] = DEPTHS,
    line_bfs: dict[str, Any] | None = None,
    synthetic: dict[str, float] | None = None,
    progress: Callable[[str], None] = lambda _: None,
    quick: bool = False,
) -> dict[str, Any]:
    """Runs both alignment benchmarks and returns the report (see the module docstring).

    The leaderboard's entry point. Cost on 2 shared CPU cores: about 25 min with the defaults
    (3 seeds, two LINE-BFS depths of 2M samples each per task and seed: LINE-BFS is 90 % of
    it); ``quick=True`` about 2 min.

    Args:
        seeds: Seeds ``0 .. seeds-1`` (views, splits, LINE-BFS, cross-validation folds).
        data: SkillKG data root (default ``$SKILLKG_DATA``).
        depths: LINE-BFS depths to select from on validation data.
        line_bfs: Other :class:`~kg.embedding.line_bfs.LineBFSConfig` fields (e.g. a smaller
            ``samples`` for a quick run).
        synthetic: :class:`~kg.update.alignment.synthetic.SyntheticConfig` fields.
        progress: Receives one line per finished step.
        quick: Overrides seeds, depths and LINE-BFS size with :data:`QUICK` (a smoke test).

    Raises:
        DataNotFoundError: The SkillKG data is not found.
        WordNetError: WordNet is not installed.
    """
    import torch

    from benchmarks.common.machine import machine_info
    from kg.update.alignment.gold import gold_task, load_gold, load_gold_sources
    from kg.update.alignment.lexical import NameReader
    from kg.update.alignment.synthetic import SyntheticConfig, two_views
    from kg.wordnet import load_wordnet

    if quick:
        seeds, depths = QUICK["seeds"], QUICK["depths"]
        line_bfs = dict(line_bfs or {}) | QUICK["line_bfs"]
    if seeds < 1:
        raise ValueError(f"seeds must be >= 1, got {seeds}")
    if not depths or any(d < 1 for d in depths):
        raise ValueError(f"depths must be positive, got {list(depths)}")
    torch.set_num_threads(1)
    line_bfs = LINE_BFS | dict(line_bfs or {})
    syn_config = SyntheticConfig(**(synthetic or {}))
    begin = time.perf_counter()
    sources = load_gold_sources(data)
    reader = NameReader(load_wordnet())
    gold = load_gold()
    dev, test = (
        gold_task(
            sources.kb_triples,
            sources.external_triples,
            sources.missed,
            gold,
            split,
            sources.descriptions,
        )
        for split in ("dev", "test")
    )
    syn_runs, gold_runs, views = [], [], []
    for seed in range(seeds):
        tv = two_views(sources.kb_triples, seed, syn_config)
        views.append(tv.stats | {"renamed": tv.renamed})
        syn_runs.append(_one_split(tv.valid, tv.test, seed, depths, line_bfs, reader))
        progress(f"seed {seed}: synthetic done ({time.perf_counter() - begin:.0f} s)")
        gold_runs.append(_one_split(dev, test, seed, depths, line_bfs, reader))
        progress(f"seed {seed}: gold done ({time.perf_counter() - begin:.0f} s)")
    syn, gold_methods = _aggregate(syn_runs), _aggregate(gold_runs)
    margins = {
        m: _summary([a[m]["hits_at_1"] - a["string"]["hits_at_1"] for a in syn_runs])
        for m in METHODS[1:]
    }
    # the method of the gold goal (and of fusion's defaults) is chosen by its dev F1
    best_gold = max(METHODS, key=lambda m: gold_methods[m]["valid_f1"]["mean"])
    return {
        "benchmark": "alignment",
        "quick": quick,
        "seeds": list(range(seeds)),
        "data": sources.path,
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
                **margins,
                **{f"met_{m}": margins[m]["mean"] >= GOAL_MARGIN for m in METHODS[1:]},
            },
            "gold_f1": {
                "goal": GOAL_GOLD_F1,
                "best_method": best_gold,
                "selected_by": "mean dev F1",
                "f1": gold_methods[best_gold]["f1"],
                "met": gold_methods[best_gold]["f1"]["mean"] >= GOAL_GOLD_F1,
            },
        },
        "fusion_defaults": _fusion_defaults(best_gold, gold_methods[best_gold]),
    }


def _fusion_defaults(method: str, chosen: dict[str, Any]) -> dict[str, Any]:
    """What fusion uses by default: the gold-dev choice.

    For ``knowledge``: whether to weigh LINE-BFS by the majority of the seeds' (dev
    cross-validated) choices, then the model of the first seed that chose so (each seed's
    model is fitted on every dev row; the seeds differ in their folds and LINE-BFS).
    """
    out = {
        "method": method,
        "threshold": round(chosen["threshold"]["mean"], 2),
        "weight": statistics.mode(chosen["weight"]) if "weight" in chosen else None,
        "depth": statistics.mode(chosen["depth"]) if "depth" in chosen else None,
        "selected_on": "gold dev rows (method by dev F1, then its selections)",
    }
    if "models" in chosen:
        uses = chosen["line_bfs_used"]
        majority = sum(uses) * 2 > len(uses)
        seed = uses.index(majority)
        out["model"] = chosen["models"][seed]
        out["model_seed"] = seed
        out["threshold"] = round(chosen["models"][seed]["threshold"], 2)
        out["depth"] = out["depth"] if majority else None
    return out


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
    quick: Annotated[
        bool, typer.Option("--quick", help="1 seed, depth 1, small LINE-BFS (a smoke test).")
    ] = False,
) -> None:
    """Align SkillKG names: synthetic two views and the hand-checked gold set (4 methods)."""
    from benchmarks.alignment_report import markdown, plot
    from benchmarks.common.cli import fail, names, run_or_exit
    from benchmarks.common.report import write_report

    try:
        chosen = tuple(int(d) for d in names(depths, "--depths"))
    except ValueError as e:
        raise fail(f"--depths takes comma-separated integers, got {depths!r}") from e
    from benchmarks.common.runs import is_reference

    if quick and out is not None and is_reference(out):
        raise fail("--quick is a smoke test: it must not write into results/ (another --out)")
    report = run_or_exit(
        run,
        seeds,
        data,
        chosen,
        {"samples": samples, "dim": dim},
        None,
        progress=typer.echo,
        quick=quick,
    )
    report["command"] = (
        "skillkg bench alignment "
        + (
            "--quick"
            if quick
            else f"--seeds {seeds} --depths {depths} --samples {samples} --dim {dim}"
        )
        + (f" --out {out}" if out else "")
    )
    table = markdown(report)
    typer.echo(table)
    if out is not None:
        for path in write_report(report, out, markdown=table, plot=lambda p: plot(report, p)):
            typer.echo(f"wrote {path}")


if __name__ == "__main__":
    typer.run(command)

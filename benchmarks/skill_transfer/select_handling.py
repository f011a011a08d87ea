"""Select the handling agent's weights on development catalogues (never on the tests).

``python -m benchmarks.skill_transfer.select_handling [--out FILE]`` generates novel-object
catalogues with seeds 100-104 (10 new beverages, every level of
:func:`kg.makedrink.novel.generate_novel`); these seeds are disjoint from the committed
evaluation catalogues (seeds 0-4) and the packaged 27 tests are not used. For every setting of
:func:`agents.handling.weight_grid` it measures the sequence accuracy over all development
tests (the mean over the four levels, so that each level weighs the same) and selects the
best, ties going to the earliest setting. The table (the selected and the ten best settings)
is written as JSON; :data:`agents.handling.DEFAULT_WEIGHTS` holds the selected setting.
"""

from __future__ import annotations

import statistics
from pathlib import Path
from typing import Annotated, Any

import typer

#: Seeds of the development catalogues (the committed evaluation ones are 0-4).
DEV_SEEDS: tuple[int, ...] = (100, 101, 102, 103, 104)
#: New beverages per development catalogue (as the committed ones).
DEV_BEVERAGES = 10


def dev_catalogues(seeds: tuple[int, ...] = DEV_SEEDS) -> list[tuple[str, int, Any]]:
    """``(level, seed, catalogue)`` of every development catalogue (generated in memory)."""
    from kg.makedrink.novel import LEVELS, generate_novel

    return [
        (level, seed, generate_novel(seed, DEV_BEVERAGES, level).catalogue)
        for level in LEVELS
        for seed in seeds
    ]


def select(seeds: tuple[int, ...] = DEV_SEEDS, progress=print) -> dict[str, Any]:
    """Score every weight setting on the development catalogues; the report (JSON-able)."""
    from agents.handling import HandlingAgent, HandlingWeights, weight_grid
    from benchmarks.skill_transfer.symbolic import judge
    from kg.makedrink import build_make_drink_kb

    grid = weight_grid()
    thresholds = sorted({w.text_threshold for w in grid})
    # per threshold: rows of (level, [features per prior], [correct per prior])
    rows: dict[float, list[tuple[str, list, list[bool]]]] = {t: [] for t in thresholds}
    for level, seed, catalogue in dev_catalogues(seeds):
        progress(f"[select handling] {level} seed {seed}")
        kb = build_make_drink_kb(catalogue)
        priors = [t.name for t in catalogue.priors()]
        tests = catalogue.tests()
        correct = {t.key: [judge(kb, catalogue, t.key, p) for p in priors] for t in tests}
        for threshold in thresholds:
            agent = HandlingAgent(weights=HandlingWeights(text_threshold=threshold)).fit(kb)
            for test in tests:
                features = [agent.features(kb, test.name, p) for p in priors]
                rows[threshold].append((level, features, correct[test.key]))
    table = []
    for weights in grid:
        by_level: dict[str, list[bool]] = {}
        for level, features, right in rows[weights.text_threshold]:
            scores = [f.score(weights) for f in features]
            best = max(range(len(scores)), key=lambda i: (scores[i], -i))
            by_level.setdefault(level, []).append(right[best])
        accuracy = {level: statistics.fmean(v) for level, v in by_level.items()}
        table.append(
            {
                "weights": weights.as_dict(),
                "accuracy": statistics.fmean(accuracy.values()),
                "by_level": accuracy,
            }
        )
    order = sorted(range(len(table)), key=lambda i: (-table[i]["accuracy"], i))
    return {
        "method": "grid search on development novel catalogues; mean accuracy over levels; "
        "ties to the earliest setting (the default first); packaged tests and evaluation "
        "catalogues (seeds 0-4) not used",
        "dev_seeds": list(seeds),
        "dev_beverages": DEV_BEVERAGES,
        "dev_tests": len(rows[thresholds[0]]),
        "grid_size": len(grid),
        "selected": table[order[0]],
        "default": table[0],
        "top10": [table[i] for i in order[:10]],
    }


def command(
    out: Annotated[Path | None, typer.Option(help="JSON table (default: print only).")] = None,
) -> None:
    """Select the handling agent's weights on development catalogues (seeds 100-104)."""
    from benchmarks.common.report import write_json

    report = select(progress=typer.echo)
    chosen = report["selected"]
    typer.echo(f"selected {chosen['weights']} dev accuracy {100 * chosen['accuracy']:.2f}%")
    typer.echo(
        f"default  {report['default']['weights']} {100 * report['default']['accuracy']:.2f}%"
    )
    if out is not None:
        write_json(report, out)
        typer.echo(f"wrote {out}")


if __name__ == "__main__":
    typer.run(command)

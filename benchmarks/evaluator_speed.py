"""Speed of the link-prediction evaluator on a synthetic graph the size of SkillKG.

``skillkg bench evaluator-speed`` (or ``python -m benchmarks.evaluator_speed``) ranks
2 x 13,148 queries over 3,064 entities, once from stored scores (the evaluator alone) and once
with a DistMult of dimension 200 scoring them, and prints median and best times against the
goal of 0.5 s.
"""

from __future__ import annotations

import os
import time
from typing import Annotated

import typer

#: Goal on the best time of one full evaluation, s.
GOAL_S = 0.5


def run(repeats: int = 5, threads: int = 2) -> list[dict[str, object]]:
    """Time the evaluator; returns one row per scorer (label, median_s, best_s, queries)."""
    import torch  # imported here: ``skillkg`` starts without torch
    from torch import Tensor

    from kg.evaluation.ranking import evaluate
    from kg.evaluation.scorers import PrecomputedScorer

    torch.set_num_threads(threads)
    num_e, num_r, n, dim = 3064, 18, 13148, 200
    gen = torch.Generator().manual_seed(0)
    flat = torch.randint(num_e * num_r * num_e, (2 * n,), generator=gen).unique()
    flat = flat[torch.randperm(flat.numel(), generator=gen)[:n]]  # n distinct triples
    triples = torch.stack([flat // (num_r * num_e), (flat // num_e) % num_r, flat % num_e], 1)
    ent = torch.randn(num_e, dim, generator=gen) / dim**0.5
    rel = torch.randn(num_r, dim, generator=gen)

    class DistMult:
        def score_tails(self, h: Tensor, r: Tensor) -> Tensor:
            return (ent[h] * rel[r]) @ ent.T

        def score_heads(self, r: Tensor, t: Tensor) -> Tensor:
            return (ent[t] * rel[r]) @ ent.T

    model = DistMult()
    with torch.inference_mode():
        pre = PrecomputedScorer(
            triples,
            model.score_tails(triples[:, 0], triples[:, 1]),
            model.score_heads(triples[:, 1], triples[:, 2]),
        )
    rows: list[dict[str, object]] = []
    result = None
    for label, scorer in (
        ("precomputed scores (evaluator only)", pre),
        ("DistMult dim 200 (scoring included)", model),
    ):
        evaluate(scorer, triples, num_e, filter_triples=triples)  # warm-up
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            result = evaluate(scorer, triples, num_e, filter_triples=triples)
            times.append(time.perf_counter() - t0)
        times.sort()
        rows.append(
            {
                "label": label,
                "median_s": times[len(times) // 2],
                "best_s": times[0],
                "queries": 2 * n,
                "entities": num_e,
                "threads": torch.get_num_threads(),
                "summary": result.summary() if result is not None else "",
            }
        )
    return rows


def command(
    repeats: Annotated[int, typer.Option(min=1, help="Timed repeats.")] = 5,
    threads: Annotated[int, typer.Option(min=1, help="Torch threads.")] = 2,
) -> None:
    """Time the link-prediction evaluator on a synthetic SkillKG-sized graph."""
    rows = run(repeats=repeats, threads=threads)
    for row in rows:
        verdict = "met" if float(row["best_s"]) <= GOAL_S else "NOT met"
        typer.echo(
            f"{row['label']}: median {row['median_s']:.3f} s, best {row['best_s']:.3f} s "
            f"({row['queries']} queries, {row['entities']} entities, {row['threads']} torch "
            f"threads, {os.cpu_count()} CPUs); goal <= {GOAL_S} s {verdict}"
        )
    typer.echo(str(rows[-1]["summary"]))


def main() -> None:
    """``python -m benchmarks.evaluator_speed``: the same as ``skillkg bench evaluator-speed``."""
    typer.run(command)


if __name__ == "__main__":
    main()

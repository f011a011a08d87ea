"""Measure the mixing evidence of stirring, swirling and carrying on the prior templates.

The threshold of the ``mixed`` check (:data:`~skillkg_env.sim.goals.checks.MIN_AGITATION`) was
chosen from these measurements, on the catalogue's *prior* templates only (never on the test
templates): the ground truths that mix (a liquid stirred, a sparkling liquid swirled, coffee
stirred after the water) against the motions that must not count as mixing (the cup picked up
and set down again after the last ingredient, a powder stirred dry before the water).

Run it as ``python -m skillkg_env.sim.goals.calibrate --seeds 0,1,2``; it prints one line a
case and seed with the trace's ``agitation_s`` and ``rotation_rev``.
"""

from __future__ import annotations

import json
from typing import Annotated

import typer

SACHET = (
    "pick(ur5.i, coffee_b.o, from material_area_1.l); pour(ur5.i, coffee_b.o, into cup.o); "
    "place(ur5.i, coffee_b.o, on material_area_1.l)"
)
WATER = (
    "pick(ur5.i, kettle.o, from material_area_2.l); pour(ur5.i, kettle.o, into cup.o); "
    "place(ur5.i, kettle.o, on material_area_2.l)"
)
STIR = (
    "pick(ur5.i, spoon.o, from stirring_area.l); stir(ur5.i, spoon.o, in cup.o); "
    "place(ur5.i, spoon.o, on stirring_area.l)"
)
CARRY = "pick(ur5.i, cup.o, from production_area.l); place(ur5.i, cup.o, on production_area.l)"
SWIRL = (
    "pick(ur5.i, cup.o, from production_area.l); swirl(ur5.i, cup.o, on production_area.l); "
    "place(ur5.i, cup.o, on production_area.l)"
)
#: (prior template, case, steps or None for its ground truth, whether it must count as mixed)
CASES: tuple[tuple[str, str, str | None, bool], ...] = (
    ("Stir_Milk_a", "ground truth: stir a liquid", None, True),
    ("Stir_Milk_a", "swirl a still liquid", SWIRL, True),
    ("Stir_Soda_c", "ground truth: swirl a sparkling liquid", None, True),
    ("Make_Coffee_a", "ground truth: scoop, water, stir", None, True),
    ("Make_Coffee_b", "ground truth: sachet, water, stir", None, True),
    ("Stir_Milk_a", "carry the cup", CARRY, False),
    ("Stir_Soda_c", "carry the cup", CARRY, False),
    ("Make_Coffee_b", "sachet, water, carry the cup", f"{SACHET}; {WATER}; {CARRY}", False),
    ("Make_Coffee_b", "sachet, dry stir, water", f"{SACHET}; {STIR}; {WATER}", False),
)


def measure(seeds: list[int]) -> list[dict[str, object]]:
    """Run every case of :data:`CASES` on ``seeds``; one record a case and seed."""
    from kg.makedrink import load_catalogue
    from kg.makedrink.oracle import ground_truth
    from skillkg_env.execution import ExecutorContext
    from skillkg_env.execution.steps import parse_steps
    from skillkg_env.sim.executor import PhysicsExecutor

    catalogue = load_catalogue()
    executor = PhysicsExecutor(ExecutorContext(catalogue, None))
    records = []
    try:
        for task, case, text, mixing in CASES:
            template = catalogue.template(task)
            if template.role != "prior":
                raise ValueError(f"{task} is not a prior template: calibrate on priors only")
            steps = ground_truth(catalogue, template) if text is None else parse_steps(text)
            for seed in seeds:
                result = executor.execute(template.name, steps, seed=seed)
                measures = executor.last_goal.measures if executor.last_goal else {}
                records.append(
                    {
                        "task": task,
                        "case": case,
                        "mixing": mixing,
                        "seed": seed,
                        "agitation_s": measures.get("agitation_s"),
                        "rotation_rev": measures.get("rotation_rev"),
                        "success": result.success,
                        "failure_reason": result.failure_reason,
                    }
                )
    finally:
        executor.close()
    return records


def command(
    seeds: Annotated[str, typer.Option("--seeds", help="Comma-separated trial seeds.")] = "0,1",
) -> None:
    """Print the mixing evidence of each case (JSON lines)."""
    try:
        numbers = [int(s) for s in seeds.split(",") if s.strip()]
    except ValueError:
        typer.echo(f"error: --seeds takes integers separated by commas, got {seeds!r}", err=True)
        raise typer.Exit(code=2) from None
    for record in measure(numbers):
        typer.echo(json.dumps(record))


if __name__ == "__main__":
    typer.run(command)

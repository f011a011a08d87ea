"""The make-drink loop: how-to text -> template -> knowledge base -> ``gym.make`` in physics.

For each how-to of the corpus (:mod:`kg.update.corpus`), the extracted template is written by
:func:`kg.update.template.update_from_howto` into the make-drink knowledge base in which that
template is a task node only, and the template becomes a prior of the environment's catalogue.
``gym.make("SkillKG/AllTasks-v0", split="train", execution="physics", kb=..., catalogue=...)``
then runs the task with the extracted template as the chosen prior, through the environments'
normal path (transfer from the knowledge base, MuJoCo execution, goal read from the state).
The catalogue's own template runs the same way, with the same reset seeds (the same trial
randomisation), as the reference.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")


def _episode(env: Any, key: str, seed: int) -> dict[str, Any]:
    env.reset(seed=seed, options={"task": key})
    action = env.unwrapped.candidate_names.index(key)
    _, _, _, _, info = env.step(action)
    return {
        "seed": seed,
        "success": bool(info["is_success"]),
        "failure_reason": info["failure_reason"],
        "sequence": info["predicted_sequence"],
    }


def run_template(path: str, seeds: Sequence[int], seed: int = 0) -> dict[str, Any]:
    """Extract one how-to, write it, and run it and the catalogue's template in physics."""
    import gymnasium as gym

    import skillkg_env  # noqa: F401 - registers the ids
    from kg.makedrink import load_catalogue
    from kg.update.corpus import kb_for, with_role
    from kg.update.howto import read_howto
    from kg.update.template import update_from_howto

    catalogue = load_catalogue()
    howto = read_howto(path)
    key = howto.task.removesuffix(".t")
    kb = kb_for(catalogue, key)
    update_from_howto(kb, howto, "rules", seed=seed, timestamp="1970-01-01T00:00:00+00:00")
    as_prior = with_role(catalogue, key, "prior")
    out: dict[str, Any] = {"template": key}
    for label, store in (("extracted", kb), ("catalogue", None)):
        env = gym.make(
            "SkillKG/AllTasks-v0",
            split="train",
            execution="physics",
            catalogue=as_prior,
            kb=store,
        )
        try:
            out[label] = [_episode(env, key, s) for s in seeds]
        finally:
            env.close()
    return out


def run_loop(
    paths: Sequence[Path], seeds: Sequence[int], workers: int = 2, progress=None
) -> list[dict[str, Any]]:
    """:func:`run_template` for every how-to, in ``workers`` processes, in path order."""
    jobs = [str(p) for p in paths]
    if workers <= 1:
        results = []
        for job in jobs:
            results.append(run_template(job, seeds))
            if progress:
                progress(1)
        return results
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(run_template, job, list(seeds)) for job in jobs]
        results = []
        for future in futures:
            results.append(future.result())
            if progress:
                progress(1)
    return results


def summarise(results: Sequence[dict[str, Any]], exact: set[str]) -> dict[str, Any]:
    """Success counts of extracted and catalogue templates, overall and for exact matches."""

    def rate(rows: list[dict[str, Any]]) -> dict[str, Any]:
        won = sum(r["success"] for r in rows)
        return {"success": won, "episodes": len(rows), "rate": won / len(rows) if rows else 0.0}

    extracted = [e for r in results for e in r["extracted"]]
    catalogue = [e for r in results for e in r["catalogue"]]
    matched = [r for r in results if r["template"] in exact]
    per_template = {
        r["template"]: {
            "extracted": [e["success"] for e in r["extracted"]],
            "catalogue": [e["success"] for e in r["catalogue"]],
            "exact_match": r["template"] in exact,
        }
        for r in results
    }
    as_well = all(
        sum(e["success"] for e in r["extracted"]) >= sum(e["success"] for e in r["catalogue"])
        for r in matched
    )
    return {
        "extracted": rate(extracted),
        "catalogue": rate(catalogue),
        "exact_match_extracted": rate([e for r in matched for e in r["extracted"]]),
        "exact_match_catalogue": rate([e for r in matched for e in r["catalogue"]]),
        "every_exact_match_as_well_as_catalogue": as_well,
        "per_template": per_template,
    }

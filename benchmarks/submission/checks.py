"""Checks of a submission that its JSON schema cannot express.

Every ``per_seed`` list has one value per seed; ``mean`` and ``std`` are the mean and sample
std (:func:`statistics.stdev`, 0 for one seed) of ``per_seed``; Hits@1 <= Hits@3 <= Hits@10;
for skill transfer the episodes recompute the accuracies (sequence accuracy over templates per
seed, execution accuracy over templates x trials per seed), every seed covers the same
templates with the same trials, and no record is repeated. Stated and recomputed figures agree
within :data:`TOLERANCE`.

These functions expect a submission that already passed the schema
(:func:`benchmarks.submission.validate_submission` runs them in that order).
"""

from __future__ import annotations

import statistics
from collections.abc import Mapping, Sequence

from benchmarks.common.stats import spread

__all__ = [
    "TOLERANCE",
    "check_link_prediction",
    "check_skill_transfer",
    "episode_accuracies",
]

#: Largest accepted difference between a stated and a recomputed figure (relative above 1).
TOLERANCE = 1e-9
RANKING_KEYS: tuple[str, ...] = ("mrr", "hits_at_1", "hits_at_3", "hits_at_10", "mr")


def _close(stated: float, expected: float) -> bool:
    return abs(stated - expected) <= TOLERANCE * max(1.0, abs(expected))


def _check_stat(
    name: str, stat: Mapping[str, object], seeds: Sequence[int], expected: Sequence[float] | None
) -> list[str]:
    """Problems of one ``{mean, std, per_seed}`` figure.

    ``per_seed`` must have one value per seed (equal to ``expected`` where given) and ``mean``
    and ``std`` must be the mean and sample std of ``per_seed``.
    """
    per_seed = [float(v) for v in stat["per_seed"]]  # type: ignore[union-attr]
    if len(per_seed) != len(seeds):
        return [f"{name}.per_seed: {len(per_seed)} values for {len(seeds)} seeds {list(seeds)}"]
    errors = []
    if expected is not None:
        for i, (value, want) in enumerate(zip(per_seed, expected, strict=True)):
            if not _close(value, want):
                errors.append(
                    f"{name}.per_seed[{i}]: stated {value!r} but the episodes give {want!r} "
                    f"(seed {seeds[i]})"
                )
    mean, std = spread(per_seed)
    for key, want in (("mean", mean), ("std", std)):
        value = float(stat[key])  # type: ignore[arg-type]
        if not _close(value, want):
            what = "mean" if key == "mean" else "sample std (statistics.stdev; 0 for one seed)"
            errors.append(f"{name}.{key}: stated {value!r} but the {what} of per_seed is {want!r}")
    return errors


def check_link_prediction(obj: Mapping[str, object]) -> list[str]:
    """Problems of a link-prediction submission: per-seed lengths, means, stds, Hits@k order."""
    seeds = obj["seeds"]
    metrics = obj["metrics"]
    errors = []
    for prefix, block in (("metrics", metrics), ("metrics.raw", metrics.get("raw"))):  # type: ignore[union-attr]
        if block is None:
            continue
        for key in RANKING_KEYS:
            errors += _check_stat(f"{prefix}.{key}", block[key], seeds, None)  # type: ignore[arg-type,index]
        hits = [block[f"hits_at_{k}"]["per_seed"] for k in (1, 3, 10)]  # type: ignore[index]
        for i, (h1, h3, h10) in enumerate(zip(*hits, strict=False)):
            if not (h1 <= h3 + TOLERANCE and h3 <= h10 + TOLERANCE):
                errors.append(f"{prefix}: seed index {i}: Hits@1 <= Hits@3 <= Hits@10 fails")
    return errors


def episode_accuracies(
    episodes: Sequence[Mapping[str, object]], seeds: Sequence[int], physics: bool
) -> tuple[list[float], list[float] | None]:
    """Per-seed sequence and execution accuracy recomputed from the episodes.

    Sequence accuracy of a seed: the mean over test templates of the template's mean
    ``sequence_correct`` over its trials (a choice may depend on the trial's observation; when
    it does not, this is the fraction of templates transferred right). Execution accuracy of
    a seed: the mean ``execution_success`` over templates x trials (``None`` unless physics).
    With the same trials for every template, both are means over templates x trials.
    """
    sequence, execution = [], []
    for seed in seeds:
        rows = [e for e in episodes if e["seed"] == seed]
        by_template: dict[object, list[bool]] = {}
        for e in rows:
            by_template.setdefault(e["template"], []).append(bool(e["sequence_correct"]))
        sequence.append(statistics.fmean(statistics.fmean(v) for v in by_template.values()))
        if physics:
            execution.append(statistics.fmean(bool(e["execution_success"]) for e in rows))
    return sequence, (execution if physics else None)


def _check_records(obj: Mapping[str, object]) -> list[str]:
    """Per-record checks: seeds known, no duplicates, execution fields fit ``execution``."""
    seeds = list(obj["seeds"])  # type: ignore[call-overload]
    physics = obj["execution"] == "physics"
    errors: list[str] = []
    seen: dict[tuple[object, object, object], int] = {}
    for i, ep in enumerate(obj["episodes"]):  # type: ignore[attr-defined]
        where = f"episodes[{i}]"
        if ep["seed"] not in seeds:
            errors.append(f"{where}.seed: {ep['seed']} is not one of seeds {seeds}")
        key = (ep["seed"], ep["template"], ep["trial"])
        if key in seen:
            errors.append(
                f"{where}: duplicate record for seed {key[0]}, template {key[1]!r}, "
                f"trial {key[2]} (also episodes[{seen[key]}])"
            )
        seen.setdefault(key, i)
        if physics and ep["execution_success"] is None:
            errors.append(f"{where}.execution_success: null, but execution is 'physics'")
        if not physics and ep["execution_success"] is not None:
            errors.append(f"{where}.execution_success: must be null when execution is 'none'")
        if ep["execution_success"] is True and ep["failure_reason"] is not None:
            errors.append(f"{where}.failure_reason: set, but execution_success is true")
    return errors


def _check_coverage(obj: Mapping[str, object]) -> list[str]:
    """Every seed covers the same templates (``templates`` if given), each the same trials."""
    seeds = list(obj["seeds"])  # type: ignore[call-overload]
    trials: dict[int, dict[str, set[int]]] = {seed: {} for seed in seeds}
    for ep in obj["episodes"]:  # type: ignore[attr-defined]
        trials[ep["seed"]].setdefault(ep["template"], set()).add(ep["trial"])
    expected = obj.get("templates")
    reference = sorted(expected) if expected is not None else None  # type: ignore[type-var]
    against = "templates" if expected is not None else f"seed {seeds[0]}"
    common: tuple[str, list[int]] | None = None
    errors = []
    for seed, by_template in trials.items():
        if not by_template:
            errors.append(f"episodes: no records for seed {seed}")
            continue
        templates = sorted(by_template)
        reference = templates if reference is None else reference
        if templates != reference:
            missing = sorted(set(reference) - set(templates))
            extra = sorted(set(templates) - set(reference))
            errors.append(
                f"episodes: seed {seed} covers other templates than {against} "
                f"(missing {missing}, extra {extra})"
            )
        for template in templates:
            have = sorted(by_template[template])
            common = common or (f"seed {seed}, template {template!r}", have)
            if have != common[1]:
                errors.append(
                    f"episodes: seed {seed}, template {template!r} has trials {have}, but "
                    f"{common[0]} has {common[1]}"
                )
    return errors


def check_skill_transfer(obj: Mapping[str, object]) -> list[str]:
    """Problems of a skill-transfer submission: episodes, and accuracies recomputed from them."""
    errors = _check_records(obj)
    if errors:
        return errors
    errors = _check_coverage(obj)
    if errors:
        return errors
    seeds = list(obj["seeds"])  # type: ignore[call-overload]
    physics = obj["execution"] == "physics"
    sequence, execution = episode_accuracies(obj["episodes"], seeds, physics)  # type: ignore[arg-type]
    metrics = obj["metrics"]
    name = "metrics.sequence_accuracy"
    errors += _check_stat(name, metrics["sequence_accuracy"], seeds, sequence)  # type: ignore[index]
    stated = metrics["execution_accuracy"]  # type: ignore[index]
    if not physics and stated is not None:
        errors.append("metrics.execution_accuracy: must be null when execution is 'none'")
    elif physics and stated is None:
        errors.append("metrics.execution_accuracy: null, but execution is 'physics'")
    elif physics:
        errors += _check_stat("metrics.execution_accuracy", stated, seeds, execution)
    return errors

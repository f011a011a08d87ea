"""Validating result submissions: the schema, the recomputed figures, the re-judged episodes.

Three layers, each naming every problem it finds:

1. the JSON schema (``benchmarks/schemas/submission.schema.json``): fields, types, ranges;
2. the figures (:mod:`benchmarks.submission.checks`): means, stds and per-seed values
   recomputed from ``per_seed`` and, for skill transfer, from the episodes;
3. the episodes themselves (:mod:`benchmarks.submission.rejudge`, skill transfer): every
   sequence judged again from the knowledge base and the catalogue, and, on request, a seeded
   sample of physics episodes simulated again.

Link-prediction submissions are checked by layers 1 and 2 (re-judging them would mean
retraining the model).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema

from benchmarks.submission.checks import check_link_prediction, check_skill_transfer

__all__ = [
    "BENCHMARKS",
    "SCHEMA_VERSION",
    "Verdict",
    "check_file",
    "check_submission",
    "load_schema",
    "validate_file",
    "validate_submission",
]

SCHEMA_VERSION = 1
#: Benchmarks a submission can be for.
BENCHMARKS: tuple[str, ...] = ("link_prediction", "skill_transfer")


@cache
def _schema_text() -> str:
    return resources.files("benchmarks").joinpath("schemas/submission.schema.json").read_text()


def load_schema() -> dict[str, object]:
    """Return the submission JSON schema (a fresh copy: mutating it changes nothing)."""
    return json.loads(_schema_text())


@cache
def _validator() -> jsonschema.Draft202012Validator:
    validator = jsonschema.Draft202012Validator
    return validator(load_schema(), format_checker=validator.FORMAT_CHECKER)


def _field(path: Sequence[object]) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


def _format_error(error: jsonschema.ValidationError) -> str:
    where = _field(error.absolute_path)
    if error.validator == "required":
        missing = error.message.split("'")[1] if "'" in error.message else error.message
        return f"{where + '.' if where else ''}{missing}: required field is missing"
    return f"{where or 'submission'}: {error.message}"


@dataclass
class Verdict:
    """The outcome of validating one submission.

    Attributes:
        problems: Every problem found, each naming its field or episode; empty when valid.
        notes: Differences that do not invalidate (another failure reason of an episode that
            failed in the re-simulation too).
        rejudged: Episodes whose sequence was judged again.
        resimulated: Distinct physics episodes simulated again.
    """

    problems: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    rejudged: int = 0
    resimulated: int = 0


def check_submission(
    obj: object,
    *,
    rejudge: bool = True,
    resimulate: int = 0,
    seed: int = 0,
    catalogue: Path | None = None,
) -> Verdict:
    """Validate a parsed submission through every layer of the module docstring.

    Args:
        obj: A parsed submission (a dict from JSON).
        rejudge: Judge every skill-transfer episode's sequence again (layer 3).
        resimulate: How many distinct physics episodes to simulate again (seeded sample).
        seed: Seed of that sample.
        catalogue: The make-drink catalogue of the benchmark (default: the packaged one).

    Returns:
        The :class:`Verdict`; the schema's problems alone when the schema fails.
    """
    if not isinstance(obj, Mapping):
        return Verdict([f"submission: expected a JSON object, got {type(obj).__name__}"])
    errors = sorted({_format_error(error) for error in _validator().iter_errors(obj)})
    if errors:
        return Verdict(errors)
    if obj["benchmark"] == "link_prediction":
        return Verdict(check_link_prediction(obj))
    verdict = Verdict(check_skill_transfer(obj))
    if rejudge:
        from benchmarks.submission.rejudge import rejudge_sequences

        verdict.problems += rejudge_sequences(obj, catalogue)
        verdict.rejudged = len(obj["episodes"])  # type: ignore[arg-type]
    if resimulate:
        from benchmarks.submission.rejudge import resimulate as simulate

        problems, notes, verdict.resimulated = simulate(obj, resimulate, seed, catalogue)
        verdict.problems += problems
        verdict.notes += notes
    return verdict


def validate_submission(obj: object, **options: Any) -> list[str]:
    """Check a submission: schema, recomputed figures, re-judged sequences.

    Semantic checks: every ``per_seed`` has one value per seed; ``mean`` and ``std`` are the
    mean and sample std (:func:`statistics.stdev`, 0 for one seed) of ``per_seed``; for skill
    transfer, the episodes recompute the accuracies (sequence accuracy over templates per seed,
    execution accuracy over templates x trials per seed), every seed covers the same templates
    with the same trials, no record is repeated, and every episode's ``sequence_correct`` is
    judged again from its template, its chosen prior and the catalogue. Figures agree within
    :data:`~benchmarks.submission.checks.TOLERANCE`.

    Args:
        obj: A parsed submission (a dict from JSON).
        **options: ``rejudge``, ``resimulate``, ``seed``, ``catalogue`` of
            :func:`check_submission`.

    Returns:
        Problems, each naming the field (``metrics.mrr.std: ...``) or the episode; empty when
        valid.
    """
    return check_submission(obj, **options).problems


def check_file(path: Path, **options: Any) -> Verdict:
    """Read a JSON submission and validate it; unreadable or malformed files are problems too.

    Args:
        path: The submission file.
        **options: As for :func:`check_submission`.
    """
    try:
        obj = json.loads(Path(path).read_text())
    except FileNotFoundError:
        return Verdict(["file not found"])
    except IsADirectoryError:
        return Verdict(["is a directory, not a submission file"])
    except (OSError, UnicodeDecodeError) as error:
        return Verdict([f"cannot read the file: {error}"])
    except json.JSONDecodeError as error:
        return Verdict([f"not valid JSON: {error}"])
    return check_submission(obj, **options)


def validate_file(path: Path, **options: Any) -> list[str]:
    """The problems of the submission file ``path`` (see :func:`check_file`)."""
    return check_file(path, **options).problems

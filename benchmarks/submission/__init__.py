"""Result submissions: building, checking and re-judging them (``skillkg validate``).

* :mod:`~benchmarks.submission.build`: a submission from a benchmark report, one file per agent;
* :mod:`~benchmarks.submission.validate`: the schema, the recomputed figures, the verdict;
* :mod:`~benchmarks.submission.checks`: the figures recomputed from ``per_seed`` and episodes;
* :mod:`~benchmarks.submission.rejudge`: episodes judged again (sequences, physics);
* :mod:`~benchmarks.submission.cli`: the ``skillkg validate`` command.
"""

from benchmarks.submission.build import export, git_commit, make_submission, submission_filename
from benchmarks.submission.checks import TOLERANCE
from benchmarks.submission.validate import (
    BENCHMARKS,
    SCHEMA_VERSION,
    Verdict,
    check_file,
    check_submission,
    load_schema,
    validate_file,
    validate_submission,
)

__all__ = [
    "BENCHMARKS",
    "SCHEMA_VERSION",
    "TOLERANCE",
    "Verdict",
    "check_file",
    "check_submission",
    "export",
    "git_commit",
    "load_schema",
    "make_submission",
    "submission_filename",
    "validate_file",
    "validate_submission",
]

"""Result submissions: building, checking and re-judging them (``skillkg validate``)."""

from benchmarks.submission.build import (
    BENCHMARKS,
    SCHEMA_VERSION,
    TOLERANCE,
    export,
    git_commit,
    load_schema,
    make_submission,
    submission_filename,
    validate_file,
    validate_submission,
)

__all__ = [
    "BENCHMARKS",
    "SCHEMA_VERSION",
    "TOLERANCE",
    "export",
    "git_commit",
    "load_schema",
    "make_submission",
    "submission_filename",
    "validate_file",
    "validate_submission",
]

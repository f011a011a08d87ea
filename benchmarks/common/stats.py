"""Figures over seeds: mean, sample standard deviation and the per-seed values.

Example:
    >>> aggregate([0.5, 1.0])["mean"]
    0.75
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from typing import Any


def spread(values: Sequence[float]) -> tuple[float, float]:
    """Mean and sample std (``statistics.stdev``; 0 for one value)."""
    mean = statistics.fmean(values)
    return mean, (statistics.stdev(values) if len(values) > 1 else 0.0)


def aggregate(values: Sequence[float]) -> dict[str, Any]:
    """``mean``, ``std`` (sample std over seeds, 0 for one) and ``per_seed``."""
    values = [float(v) for v in values]
    mean, std = spread(values)
    return {"mean": mean, "std": std, "per_seed": values}

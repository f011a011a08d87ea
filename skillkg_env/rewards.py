"""Reward terms of the environments: named, weighted, summed.

Every step's reward is the sum of its terms; ``info["reward_terms"]`` holds each weighted term,
so ``reward == sum(info["reward_terms"].values())``. Weights can be changed with the
environments' ``reward_weights`` argument (a mapping from term name to weight).

Template selection (one step per episode), term (default weight): value before weighting

* ``execution_success`` (1.0): 1 if the executed transfer reached the task's goal, else 0.
* ``sequence_correct`` (0.0): 1 if the transferred sequence equals the ground truth.

Primitive level (one step per primitive):

* ``goal_reached`` (1.0): 1 on the step the task's goal first holds.
* ``invalid_action`` (-0.1): 1 if the primitive could not run (its preconditions failed).
* ``step`` (-0.01): 1 on every step.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

TEMPLATE_WEIGHTS: dict[str, float] = {"execution_success": 1.0, "sequence_correct": 0.0}
PRIMITIVE_WEIGHTS: dict[str, float] = {"goal_reached": 1.0, "invalid_action": -0.1, "step": -0.01}


def check_weights(
    weights: Mapping[str, object] | None, defaults: Mapping[str, float], owner: str
) -> dict[str, float]:
    """Merge user weights over the defaults, checking names and values.

    Args:
        weights: Term name to weight (a subset of the terms), or ``None``.
        defaults: The environment's terms and default weights.
        owner: The environment id (named in errors).

    Returns:
        Every term's weight.

    Raises:
        ValueError: For an unknown term or a weight that is not a finite number.
    """
    merged = dict(defaults)
    if weights is None:
        return merged
    if not isinstance(weights, Mapping):
        raise ValueError(
            f"{owner}: reward_weights must be a mapping from term to weight, got "
            f"{type(weights).__name__}; terms: {', '.join(defaults)}"
        )
    for name, value in weights.items():
        if name not in defaults:
            raise ValueError(
                f"{owner}: unknown reward term {name!r} in reward_weights; terms: "
                f"{', '.join(defaults)}"
            )
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{owner}: reward weight {name!r} must be a number, got {value!r}")
        if not math.isfinite(value):
            raise ValueError(f"{owner}: reward weight {name!r} must be finite, got {value!r}")
        merged[name] = float(value)
    return merged


def weighted(values: Mapping[str, float], weights: Mapping[str, float]) -> dict[str, float]:
    """Each term's value times its weight, in the weights' order."""
    return {name: weight * float(values.get(name, 0.0)) for name, weight in weights.items()}


def template_terms(
    execution_success: bool, sequence_correct: bool, weights: Mapping[str, float]
) -> dict[str, float]:
    """The weighted terms of one template-selection step."""
    return weighted(
        {
            "execution_success": float(execution_success),
            "sequence_correct": float(sequence_correct),
        },
        weights,
    )


def primitive_terms(
    goal_reached: bool, invalid_action: bool, weights: Mapping[str, float]
) -> dict[str, float]:
    """The weighted terms of one primitive step."""
    return weighted(
        {"goal_reached": float(goal_reached), "invalid_action": float(invalid_action), "step": 1.0},
        weights,
    )


def total(terms: Mapping[str, float]) -> float:
    """The reward: the sum of the weighted terms."""
    return float(sum(terms.values()))

"""The failure type of the robot's motions and of the primitives built on them."""

from __future__ import annotations

#: Failure reasons of a motion or a primitive (its outcome's ``failure_reason`` starts with one).
REASONS = (
    "ik_unreachable",
    "plan_failed",
    "grasp_failed",
    "not_holding",
    "dropped",
    "nothing_scooped",
    "spilled",
    "collision",
    "timeout",
    "unstable",
)


class PrimitiveError(Exception):
    """A motion or a primitive could not be carried out.

    Args:
        reason: One of :data:`REASONS`.
        detail: What exactly happened (free text).
    """

    def __init__(self, reason: str, detail: str = "") -> None:
        if reason not in REASONS:
            raise ValueError(f"unknown failure reason {reason!r}; use one of {REASONS}")
        super().__init__(f"{reason}: {detail}" if detail else reason)
        self.reason = reason
        self.detail = detail

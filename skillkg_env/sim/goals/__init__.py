"""Goal checks read from the simulation: was the drink poured, stirred, made?

* :mod:`~skillkg_env.sim.goals.trace`: :class:`Trace`, the step observer recording what the
  physics did that a final state cannot show (arrivals, mixing, steeping, spoonfuls, the
  tools' motions).
* :mod:`~skillkg_env.sim.goals.checks`: :func:`check_goal` per task type, on the final state
  and the trace, each condition a :class:`GoalCheck` declared ``measured`` or ``rule``, with
  its thresholds.

The state queries they use (particles in containers, what is held, what stands) are
:mod:`skillkg_env.sim.world.queries`, shared with the primitives.
"""

from skillkg_env.sim.goals.checks import (
    CHECK_KINDS,
    FOAM_TIME,
    KEEP_FRACTION,
    MEASURED,
    MIN_AGITATION,
    OVERDOSE,
    POUR_FRACTION,
    RULE,
    SPILL_FRACTION,
    STEEP_TIME,
    GoalCheck,
    GoalResult,
    check_goal,
    conditions,
    in_cup,
    standing,
    start_counts,
)
from skillkg_env.sim.goals.trace import SAMPLE_EVERY, UPRIGHT_TILT, Trace

__all__ = [
    "CHECK_KINDS",
    "FOAM_TIME",
    "KEEP_FRACTION",
    "MEASURED",
    "MIN_AGITATION",
    "OVERDOSE",
    "POUR_FRACTION",
    "RULE",
    "SAMPLE_EVERY",
    "SPILL_FRACTION",
    "STEEP_TIME",
    "UPRIGHT_TILT",
    "GoalCheck",
    "GoalResult",
    "Trace",
    "check_goal",
    "conditions",
    "in_cup",
    "standing",
    "start_counts",
]

"""Goal checks read from the simulation: was the drink poured, stirred, made?

* :mod:`~skillkg_env.sim.goals.trace`: :class:`Trace`, the step observer recording what the
  physics did that a final state cannot show (stirring, swirling, dipping, foaming).
* :mod:`~skillkg_env.sim.goals.checks`: :func:`check_goal` per task type, on the final state
  and the trace, with its thresholds.

The state queries they use (particles in containers, what is held, what stands) are
:mod:`skillkg_env.sim.world.queries`, shared with the primitives.
"""

from skillkg_env.sim.goals.checks import (
    DIP_STROKES,
    FOAM_TIME,
    KEEP_FRACTION,
    MIN_PARTICLE_TRAVEL,
    MIN_TURNS,
    POUR_FRACTION,
    SOLID_FORMS,
    SPILL_FRACTION,
    SPOONFUL_MAX,
    SPOONFUL_MIN,
    STEEP_TIME,
    GoalResult,
    check_goal,
    in_cup,
    standing,
    start_counts,
)
from skillkg_env.sim.goals.trace import SAMPLE_EVERY, UPRIGHT_TILT, Trace

__all__ = [
    "DIP_STROKES",
    "FOAM_TIME",
    "KEEP_FRACTION",
    "MIN_PARTICLE_TRAVEL",
    "MIN_TURNS",
    "POUR_FRACTION",
    "SAMPLE_EVERY",
    "SOLID_FORMS",
    "SPILL_FRACTION",
    "SPOONFUL_MAX",
    "SPOONFUL_MIN",
    "STEEP_TIME",
    "UPRIGHT_TILT",
    "GoalResult",
    "Trace",
    "check_goal",
    "in_cup",
    "standing",
    "start_counts",
]

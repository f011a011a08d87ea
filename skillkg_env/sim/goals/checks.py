"""The goal check of each task type, read from the final state and the goal trace.

Nothing here looks at the action sequence that was executed: every check reads the MuJoCo state
(poses, welds, particles inside cavities, :mod:`skillkg_env.sim.world.queries`) or the
:class:`~skillkg_env.sim.goals.trace.Trace`, a step observer that records from the physics what
a final state cannot show (how the spoon moved inside the cup, whether the tea bag went up and
down in the water, how the cup moved while held).

Per task type (:func:`check_goal`; the thresholds are the module constants):

* **Pour**: a tea bag rests inside the cup; a poured drink has at least :data:`POUR_FRACTION`
  of its dose in the cup; a scooped one (jar, tin) one spoonful: between
  :data:`SPOONFUL_MIN` and :data:`SPOONFUL_MAX` particles (a drink poured from its jar is
  ruined); at most :data:`SPILL_FRACTION` of a dose spilled.
* **Stir**: the drink still in the cup (at least :data:`KEEP_FRACTION` of what the cup held at
  the start) and *mixed*: a tea bag dipped (:data:`DIP_STROKES` strokes with the pouch in
  water) and taken out of the cup; any other drink stirred (the spoon's bowl circled
  :data:`MIN_TURNS` times inside the cup, particles moving) or swirled (the held cup moved
  round :data:`MIN_TURNS` times, upright). A carbonated drink foams over when a moving spoon
  touches it (a modelling rule: the gas is not simulated): stirring it fails. A powder,
  granules or leaves (:data:`SOLID_FORMS`) settle unless a spoon stirs them (a modelling rule:
  dissolving is not simulated): swirling the cup does not mix them. A tea bag is
  porous (liquid particles pass through its pouch, see :mod:`skillkg_env.sim.world.build`): it
  steeps while its pouch is below the water's surface.
* **Make**: the beverage in the cup as for Pour, the water poured (:data:`POUR_FRACTION` of its
  dose), mixed as for Stir.
* Always: nothing held, the cup and every object standing (within
  :data:`~skillkg_env.sim.goals.trace.UPRIGHT_TILT` of upright: nothing knocked over), nothing
  but a tea bag inside the cup (a sachet or a can dropped in it has not been poured: its
  particles are in the cup only because their container is).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from skillkg_env.sim.goals.trace import UPRIGHT_TILT, Trace
from skillkg_env.sim.world.build import World
from skillkg_env.sim.world.layout import is_stock
from skillkg_env.sim.world.queries import held, inside, point_inside, spilled, upright
from skillkg_env.sim.world.scene import TABLE_TOP_Z

POUR_FRACTION = 0.5  # of a poured dose that must reach the cup
SPILL_FRACTION = 0.25  # of a dose that may land outside every container
SPOONFUL_MIN = 2  # particles of a scooped beverage in the cup, at least
SPOONFUL_MAX = 8  # and at most (more: poured from the stock, not a spoonful)
KEEP_FRACTION = 0.8  # of the cup's initial content that must still be in it after mixing
MIN_TURNS = 2.0  # revolutions of the spoon's bowl (or of the held cup) for "stirred"/"swirled"
MIN_PARTICLE_TRAVEL = 0.01  # m, mean path of the cup's particles relative to the cup
DIP_STROKES = 2  # up-and-down strokes of the pouch inside the cup
STEEP_TIME = 0.3  # s, the pouch under the water's surface in the cup at least this long
FOAM_TIME = 0.1  # s, a moving spoon touching a carbonated drink this long makes it foam over
IN_CUP_SLACK = 0.01  # m, tolerance of "an object (a tea bag's pouch) lies in the cup"
FALLEN_DEPTH = 0.05  # m, an object this far below the table top fell off it
SOLID_FORMS = frozenset({"powder", "granules", "leaves"})  # forms only a spoon mixes


def standing(world: World, name: str) -> bool:
    """Whether object ``name`` stands (within :data:`UPRIGHT_TILT` of upright)."""
    return upright(world, name, UPRIGHT_TILT)


def in_cup(world: World, name: str, cup: str) -> bool:
    """Whether object ``name`` (a tea bag: its pouch) lies inside ``cup``'s cavity."""
    site = f"{name}/pouch" if world.objects[name].kind == "tea_bag" else None
    point = world.site(site) if site else world.pose(name)[0]
    return point_inside(world, point, cup, IN_CUP_SLACK)


@dataclass(frozen=True)
class GoalResult:
    """The goal check of a task.

    Attributes:
        satisfied: Whether every condition holds.
        unmet: What does not hold, e.g. ``"coffee_e.o in cup: 5 < 12 particles"``.
        measures: The quantities read (particle counts, the trace's evidence).
    """

    satisfied: bool
    unmet: tuple[str, ...]
    measures: dict[str, object]


def start_counts(world: World, cup: str = "cup") -> dict[str, int]:
    """Particles of each substance inside the cup now (call it at the start)."""
    substances = {s for (s, _) in world.groups}
    return {s: int(inside(world, world.substance_ids(s), cup).sum()) for s in sorted(substances)}


def check_goal(world: World, trace: Trace, initial: dict[str, int], cup: str = "cup") -> GoalResult:
    """Check the task type's goal on the world's current state (see the module docstring).

    Args:
        world: The world after the execution.
        trace: The trace that observed the execution.
        initial: :func:`start_counts` at the start.
        cup: Simulation name of the cup.
    """
    task_type = world.template.task_type
    beverage = world.beverage
    water = world.catalogue_water
    unmet: list[str] = []
    measures: dict[str, object] = dict(trace.summary())
    counts = {}
    for substance in sorted({s for (s, _) in world.groups}):
        ids = world.substance_ids(substance)
        counts[substance] = {
            "in_cup": int(inside(world, ids, cup).sum()),
            "spilled": int(spilled(world, ids).sum()),
            "total": int(ids.size),
        }
    measures["particles"] = counts
    if task_type in ("Pour_Drink", "Make_Drink"):
        unmet += _beverage_in_cup(world, counts, cup)
    if task_type == "Make_Drink":
        unmet += _poured(water, counts, world.doses.get(water, 0))
    if task_type in ("Stir_Drink", "Make_Drink"):
        if task_type == "Stir_Drink":
            for substance, start in initial.items():
                now = counts.get(substance, {}).get("in_cup", 0)
                if start and now < KEEP_FRACTION * start:
                    unmet.append(f"{substance} left the cup: {now} of {start} particles remain")
        unmet += _mixed(world, trace, beverage.form, cup)
    unmet += _tidy(world, cup)
    measures["unmet"] = list(unmet)
    return GoalResult(not unmet, tuple(unmet), measures)


def _beverage_in_cup(world: World, counts: dict, cup: str) -> list[str]:
    beverage = world.beverage
    if beverage.packaging == "tea_bag":
        if beverage.key in held(world):
            return []  # reported as held by the tidiness check
        task_type = world.template.task_type
        if task_type == "Make_Drink":
            return []  # a made tea has its bag dipped and taken out (checked as mixing)
        return [] if in_cup(world, beverage.key, cup) else [f"{beverage.name} is not in the cup"]
    count = counts.get(beverage.name, {"in_cup": 0, "spilled": 0})
    if is_stock(beverage):
        out = []
        if count["in_cup"] < SPOONFUL_MIN:
            out.append(f"{beverage.name} in cup: {count['in_cup']} < {SPOONFUL_MIN} particles")
        if count["in_cup"] > SPOONFUL_MAX:
            out.append(
                f"{beverage.name} in cup: {count['in_cup']} > {SPOONFUL_MAX} particles "
                "(not a spoonful)"
            )
        if count["spilled"] > SPILL_FRACTION * SPOONFUL_MAX:
            out.append(f"{beverage.name} spilled: {count['spilled']} particles")
        return out
    return _poured(beverage.name, counts, world.doses.get(beverage.name, 0))


def _poured(substance: str, counts: dict, dose: int) -> list[str]:
    count = counts.get(substance, {"in_cup": 0, "spilled": 0})
    out = []
    need = math.ceil(POUR_FRACTION * dose)
    if count["in_cup"] < need:
        out.append(f"{substance} in cup: {count['in_cup']} < {need} particles")
    if count["spilled"] > SPILL_FRACTION * dose:
        out.append(f"{substance} spilled: {count['spilled']} of {dose} particles")
    return out


def _mixed(world: World, trace: Trace, form: str, cup: str) -> list[str]:
    beverage = world.beverage
    out = []
    if beverage.packaging == "tea_bag":
        if trace.dip_strokes < DIP_STROKES:
            out.append(f"tea bag not dipped: {trace.dip_strokes} < {DIP_STROKES} strokes")
        if trace.steep_time < STEEP_TIME:
            out.append(f"tea bag not steeped: {trace.steep_time:.2f} s in water")
        if in_cup(world, beverage.key, cup):
            out.append("tea bag left in the cup")
        return out
    moving = trace.particle_travel >= MIN_PARTICLE_TRAVEL
    stirred = trace.stir_turns >= MIN_TURNS and moving
    swirled = trace.swirl_turns >= MIN_TURNS and moving and form not in SOLID_FORMS
    if not (stirred or swirled):
        settles = f" ({form} settles unless a spoon stirs it)" if form in SOLID_FORMS else ""
        out.append(
            f"not mixed{settles}: spoon {trace.stir_turns:.1f} turns, cup "
            f"{trace.swirl_turns:.1f} turns, particles moved {trace.particle_travel:.3f} m"
        )
    if form == "sparkling_liquid" and trace.foam_time >= FOAM_TIME:
        out.append(f"foamed over: the spoon stirred the carbonated drink {trace.foam_time:.2f} s")
    return out


def _tidy(world: World, cup: str) -> list[str]:
    out = [f"{name} is still held" for name in held(world)]
    for name in world.objects:
        if name in held(world):
            continue
        if name != cup and in_cup(world, name, cup):
            if world.objects[name].kind == "tea_bag":
                continue  # a bag in the cup leans as it likes
            out.append(f"{name} is inside the cup")
            continue
        if not standing(world, name):
            out.append(f"{name} knocked over")
        elif world.pose(name)[0][2] < TABLE_TOP_Z - FALLEN_DEPTH:
            out.append(f"{name} fell off the table")
    return out

"""The goal check of each task type, read from the final state and the goal trace.

Nothing here looks at the action sequence that was executed, nor at the beverage's category,
form, packaging or the template's name: every check reads the MuJoCo state (poses, welds,
particles inside cavities, :mod:`skillkg_env.sim.world.queries`), the objects' physical
models (a package's container model from the catalogue: is it a stock, is the package itself
the serving) or the :class:`~skillkg_env.sim.goals.trace.Trace`, a step observer that records
from the physics what a final state cannot show. Each check declares its kind
(:data:`MEASURED` or :data:`RULE`); a rule stands for physics the simulation does not model,
and its inputs are declared beside it.

Per task type (:func:`check_goal`; the thresholds are the module constants):

* **Pour** (``served``, measured): the serving is in the cup. A package that is itself the
  serving (``droppable``: a tea bag) rests inside the cup; a poured content has at least
  :data:`POUR_FRACTION` of its dose in the cup and at most :data:`SPILL_FRACTION` of it
  spilled; a stock's serving is the spoonful the scoop lifted out of it (the particles pinned
  in the bowl as it left the stock, :attr:`Trace.lifted`): at least :data:`POUR_FRACTION` of
  it in the cup, and no more than :data:`OVERDOSE` spoonfuls (more came from pouring the
  stock).
* **Stir** (measured): the drink still in the cup (``kept``: at least :data:`KEEP_FRACTION`
  of what the cup held at the start) and ``mixed``: the content was agitated (moving relative
  to the cup faster than :data:`~skillkg_env.sim.goals.trace.AGITATED_SPEED` on average, while
  the spoon's bowl is in it or the cup is held) at least :data:`MIN_AGITATION` s *since the
  last ingredient went in*, water included (:attr:`Trace.agitation_s`, reset by every
  arrival: a powder stirred dry before the water does not count). Stirring and swirling are
  judged by the same measure, whatever the content; a bag's drink is ``steeped`` instead (its
  pouch under water :data:`STEEP_TIME` s of full immersion, however it got there) and the bag
  taken out (``bag_removed``).
* **Make**: the serving as for Pour (a bag's: steeped and taken out), the water poured
  (``water_in``), mixed as for Stir.
* Always (measured, ``tidy``): nothing held, the cup and every object standing (within
  :data:`~skillkg_env.sim.goals.trace.UPRIGHT_TILT` of upright: nothing knocked over), nothing
  on the floor, nothing inside the cup but a package that is itself a serving (a sachet or a
  can dropped in it has not been poured: its particles are in the cup only because their
  container is).
* Rule ``no_foam`` (Stir and Make with a carbonated substance): a carbonated drink foams over
  when a moving spoon touches it :data:`FOAM_TIME` s (the gas is not simulated; its input is
  the catalogue form's ``carbonated`` and the trace's ``foam_time``).

How the thresholds were chosen (never on the test templates):

* :data:`MIN_AGITATION` from the prior templates (``python -m
  skillkg_env.sim.goals.calibrate --seeds 0,1``, :mod:`skillkg_env.sim.goals.calibrate`;
  seeds 0 and 1, the trace's ``agitation_s``): the motions that mix gave 2.60 and 2.64 s
  (Stir_Milk_a's stir), 2.10 and 2.44 s (Stir_Soda_c's swirl at the 14 deg tilt of the time;
  a still liquid swirled the same), 2.60 s (Make_Coffee_a) and 2.62 s (Make_Coffee_b); picking
  the cup up and setting it down after the last ingredient gave 0.36 to 0.54 s, a powder
  stirred dry before the water 0.00 s (the water's arrival resets it). 1.5 s is 2.8 times the
  most that carrying gave and 0.7 times the least that a swirl gave. Seeds 0-4 then showed a
  14 deg swirl leaving a packed layer jammed (0.92 s on seed 2); the tilt was raised on the
  same prior cases (:data:`~skillkg_env.sim.primitives.mix.SWIRL_TILT`, 22 deg: 1.88 to
  3.76 s over seeds 0-4) and the threshold kept. The net turn of the content about the cup's axis
  (``rotation_rev``) does not separate them (a swirl 0.08 to 0.09 rev, carrying 0.05 to 0.10
  rev, a stir 0.35 to 0.69 rev): it is reported as evidence only.
* :data:`STEEP_TIME` from the same prior templates (seeds 0 and 1, the trace's ``steep_s``):
  Make_Tea_a's ground truth (the bag in the cup while the water is poured, then dipped) gave
  13.6 and 14.4 s, Stir_Tea_a's (dipped) 4.9 and 4.7 s, and merely taking Stir_Tea_a's bag
  out of the water, no stroke, 3.3 and 3.2 s; a bag that never met the water gets 0 s. 1 s is
  under a third of the least of these, so a bag really under water passes however it got
  there, and a dry one cannot.
* The others are the fractions a serving is judged by.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from skillkg_env.sim.goals.trace import UPRIGHT_TILT, Trace
from skillkg_env.sim.world.build import World
from skillkg_env.sim.world.queries import held, inside, point_inside, spilled, upright
from skillkg_env.sim.world.scene import TABLE_TOP_Z

MEASURED = "measured"  # a check read from the simulated state
RULE = "rule"  # a check standing for physics the simulation does not model
POUR_FRACTION = 0.5  # of a serving that must reach the cup
SPILL_FRACTION = 0.25  # of a poured dose that may land outside every container
OVERDOSE = 2  # spoonfuls: a cup holding more of a stock was poured from it, not served
KEEP_FRACTION = 0.8  # of the cup's initial content that must still be in it after mixing
MIN_AGITATION = 1.5  # s the content is agitated (stirred, swirled) after the last arrival
STEEP_TIME = 1.0  # s of full immersion of a bag's pouch in the cup's water
FOAM_TIME = 0.1  # s, a moving spoon touching a carbonated drink this long makes it foam over
IN_CUP_SLACK = 0.01  # m, tolerance of "an object (a tea bag's pouch) lies in the cup"
FALLEN_DEPTH = 0.05  # m, an object this far below the table top fell off it


@dataclass(frozen=True)
class GoalCheck:
    """One condition of a goal, evaluated.

    Attributes:
        name: What it checks (``served``, ``water_in``, ``kept``, ``mixed``, ``steeped``,
            ``bag_removed``, ``tidy``, ``no_foam``).
        kind: :data:`MEASURED` or :data:`RULE`.
        passed: Whether it holds.
        unmet: What does not hold (empty when it passed).
    """

    name: str
    kind: str
    passed: bool
    unmet: tuple[str, ...] = ()

    def as_dict(self) -> dict[str, object]:
        """A plain-dict form (for ``info`` and reports)."""
        return {"name": self.name, "kind": self.kind, "passed": self.passed, "unmet": self.unmet}


#: Every check, with its kind (a check is one of these).
CHECK_KINDS: dict[str, str] = {
    "served": MEASURED,
    "water_in": MEASURED,
    "kept": MEASURED,
    "mixed": MEASURED,
    "steeped": MEASURED,
    "bag_removed": MEASURED,
    "tidy": MEASURED,
    "no_foam": RULE,
}


@dataclass(frozen=True)
class GoalResult:
    """The goal check of a task.

    Attributes:
        satisfied: Whether every condition holds.
        unmet: What does not hold, e.g. ``"coffee_e.o in cup: 5 < 12 particles"``.
        measures: The quantities read (particle counts, the trace's evidence).
        checks: Each condition evaluated, with its kind.
    """

    satisfied: bool
    unmet: tuple[str, ...]
    measures: dict[str, object]
    checks: tuple[GoalCheck, ...] = ()

    @property
    def satisfied_measured(self) -> bool:
        """Whether every measured condition holds (the declared rules left out)."""
        return all(c.passed for c in self.checks if c.kind == MEASURED)


def standing(world: World, name: str) -> bool:
    """Whether object ``name`` stands (within :data:`UPRIGHT_TILT` of upright)."""
    return upright(world, name, UPRIGHT_TILT)


def in_cup(world: World, name: str, cup: str) -> bool:
    """Whether object ``name`` (a bag: its pouch) lies inside ``cup``'s cavity."""
    site = f"{name}/pouch" if world.objects[name].kind == "bag" else None
    point = world.site(site) if site else world.pose(name)[0]
    return point_inside(world, point, cup, IN_CUP_SLACK)


def start_counts(world: World, cup: str = "cup") -> dict[str, int]:
    """Particles of each substance inside the cup now (call it at the start)."""
    substances = {s for (s, _) in world.groups}
    return {s: int(inside(world, world.substance_ids(s), cup).sum()) for s in sorted(substances)}


Condition = Callable[["_Judge"], list[str]]


class _Judge:
    """The state a goal is judged on, and one method per condition (its unmet parts)."""

    def __init__(self, world: World, trace: Trace, initial: dict[str, int], cup: str) -> None:
        self.world, self.trace, self.initial, self.cup = world, trace, initial, cup
        self.beverage = world.template.beverages[0]
        self.entity = f"{self.beverage}.o"
        self.package = world.objects[world.sim_name(self.entity)]
        self.counts = {}
        for substance in sorted({s for (s, _) in world.groups}):
            ids = world.substance_ids(substance)
            self.counts[substance] = {
                "in_cup": int(inside(world, ids, cup).sum()),
                "spilled": int(spilled(world, ids).sum()),
                "total": int(ids.size),
            }

    def count(self, substance: str) -> dict[str, int]:
        return self.counts.get(substance, {"in_cup": 0, "spilled": 0, "total": 0})

    def poured(self, substance: str) -> list[str]:
        count, dose = self.count(substance), self.world.doses.get(substance, 0)
        out = []
        need = math.ceil(POUR_FRACTION * dose)
        if count["in_cup"] < need:
            out.append(f"{substance} in cup: {count['in_cup']} < {need} particles")
        if count["spilled"] > SPILL_FRACTION * dose:
            out.append(f"{substance} spilled: {count['spilled']} of {dose} particles")
        return out

    # ---------------------------------------------------------------- conditions
    def served(self) -> list[str]:
        container = self.package.container
        name = self.package.name
        if container.droppable:
            if name in held(self.world):
                return []  # reported as held by the tidiness check
            return (
                [] if in_cup(self.world, name, self.cup) else [f"{self.entity} is not in the cup"]
            )
        if not container.scoopable:
            return self.poured(self.entity)
        count = self.count(self.entity)
        lifted = self.trace.lifted.get(self.entity, 0)
        out = []
        if lifted == 0:
            out.append(f"no spoonful of {self.entity} was lifted out of {name}")
        need = max(1, math.ceil(POUR_FRACTION * lifted))
        if count["in_cup"] < need:
            out.append(f"{self.entity} in cup: {count['in_cup']} < {need} particles")
        if lifted and count["in_cup"] > OVERDOSE * lifted:
            out.append(
                f"{self.entity} in cup: {count['in_cup']} particles, more than {OVERDOSE} "
                f"spoonfuls of {lifted} (not a spoonful)"
            )
        if count["spilled"] > SPILL_FRACTION * OVERDOSE * self.world.doses.get(self.entity, 0):
            out.append(f"{self.entity} spilled: {count['spilled']} particles")
        return out

    def water_in(self) -> list[str]:
        return self.poured(self.world.catalogue_water)

    def kept(self) -> list[str]:
        out = []
        for substance, start in self.initial.items():
            now = self.count(substance)["in_cup"]
            if start and now < KEEP_FRACTION * start:
                out.append(f"{substance} left the cup: {now} of {start} particles remain")
        return out

    def mixed(self) -> list[str]:
        trace = self.trace
        if trace.agitation_s >= MIN_AGITATION:
            return []
        return [
            f"not mixed: the content was agitated {trace.agitation_s:.2f} < {MIN_AGITATION} s "
            f"since the last ingredient went in (t = {trace.last_arrival_s:.1f} s; spoon "
            f"{trace.stir_turns:.1f} turns, cup {trace.swirl_turns:.1f} turns in all)"
        ]

    def steeped(self) -> list[str]:
        steep = self.trace.steep_s
        if steep >= STEEP_TIME:
            return []
        return [f"{self.entity} not steeped: {steep:.2f} < {STEEP_TIME} s under water"]

    def bag_removed(self) -> list[str]:
        if in_cup(self.world, self.package.name, self.cup):
            return [f"{self.entity} left in the cup"]
        return []

    def no_foam(self) -> list[str]:
        foam = self.trace.foam_time
        if foam < FOAM_TIME:
            return []
        return [f"foamed over: a moving spoon stirred the carbonated drink {foam:.2f} s"]

    def tidy(self) -> list[str]:
        world, cup = self.world, self.cup
        holding = held(world)
        out = [f"{name} is still held" for name in holding]
        for name, obj in world.objects.items():
            if name in holding:
                continue
            if name != cup and in_cup(world, name, cup):
                if obj.container is not None and obj.container.droppable:
                    continue  # a serving package in the cup leans as it likes
                out.append(f"{name} is inside the cup")
                continue
            if not standing(world, name):
                out.append(f"{name} knocked over")
            elif world.pose(name)[0][2] < TABLE_TOP_Z - FALLEN_DEPTH:
                out.append(f"{name} fell off the table")
        return out


def conditions(world: World) -> list[str]:
    """The names of the conditions of ``world``'s task (see the module docstring)."""
    task_type = world.template.task_type
    package = world.objects[world.sim_name(f"{world.template.beverages[0]}.o")]
    bag = package.container is not None and package.container.droppable
    names = []
    if task_type == "Pour_Drink" or (task_type == "Make_Drink" and not bag):
        names.append("served")
    if task_type == "Make_Drink":
        names.append("water_in")
    if task_type == "Stir_Drink":
        names.append("kept")
    if task_type in ("Stir_Drink", "Make_Drink"):
        names += ["steeped", "bag_removed"] if bag else ["mixed"]
        if world.carbonated:
            names.append("no_foam")
    names.append("tidy")
    return names


def check_goal(world: World, trace: Trace, initial: dict[str, int], cup: str = "cup") -> GoalResult:
    """Check the task type's goal on the world's current state (see the module docstring).

    Args:
        world: The world after the execution.
        trace: The trace that observed the execution.
        initial: :func:`start_counts` at the start.
        cup: Simulation name of the cup.
    """
    judge = _Judge(world, trace, initial, cup)
    checks = []
    for name in conditions(world):
        unmet = tuple(getattr(judge, name)())
        checks.append(GoalCheck(name, CHECK_KINDS[name], not unmet, unmet))
    unmet_all = tuple(u for c in checks for u in c.unmet)
    measures: dict[str, object] = dict(trace.summary())
    measures["particles"] = judge.counts
    measures["unmet"] = list(unmet_all)
    measures["checks"] = {c.name: c.kind for c in checks}
    return GoalResult(not unmet_all, unmet_all, measures, tuple(checks))

"""Goal checks read from the simulation: was the drink poured, stirred, made?

Nothing here looks at the action sequence that was executed: every check reads the MuJoCo state
(poses, welds, particles inside cavities) or the :class:`Trace`, a step observer that records
from the physics what a final state cannot show (how the spoon moved inside the cup, whether the
tea bag went up and down in the water, how the cup moved while held).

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
  porous (liquid particles pass through its pouch, see :mod:`skillkg_env.sim.world`): it
  steeps while its pouch is below the water's surface.
* **Make**: the beverage in the cup as for Pour, the water poured (:data:`POUR_FRACTION` of its
  dose), mixed as for Stir.
* Always: nothing held, the cup and every object standing upright (nothing knocked over),
  nothing but a tea bag inside the cup (a sachet or a can dropped in it has not been poured:
  its particles are in the cup only because their container is).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from skillkg_env.sim.objects import cavity
from skillkg_env.sim.particles import in_cavity
from skillkg_env.sim.scene import TABLE_TOP_Z, grasp_weld_id
from skillkg_env.sim.world import LIQUID_FORMS, World, is_stock

POUR_FRACTION = 0.5  # of a poured dose that must reach the cup
SPILL_FRACTION = 0.25  # of a dose that may land outside every container
SPOONFUL_MIN = 2  # particles of a scooped beverage in the cup, at least
SPOONFUL_MAX = 8  # and at most (more: poured from the stock, not a spoonful)
KEEP_FRACTION = 0.8  # of the cup's initial content that must still be in it after mixing
MIN_TURNS = 2.0  # revolutions of the spoon's bowl (or of the held cup) for "stirred"/"swirled"
MIN_PARTICLE_TRAVEL = 0.01  # m, mean path of the cup's particles relative to the cup
DIP_STROKES = 2  # up-and-down strokes of the pouch inside the cup
STROKE_AMPLITUDE = 0.015  # m, a stroke counts from this vertical travel
STEEP_TIME = 0.3  # s, the pouch under the water's surface in the cup at least this long
FOAM_TIME = 0.1  # s, a moving spoon touching a carbonated drink this long makes it foam over
UPRIGHT_TILT = math.radians(25)  # rad, an object standing (or lying flat) tilts less
HEAP_HEIGHT = 0.03  # m, above a container's cavity a particle still counts as in it
SAMPLE_EVERY = 10  # physics steps between trace samples
MOVING_SPEED = 0.01  # m/s, below this a held cup or the spoon counts as still
SOLID_FORMS = frozenset({"powder", "granules", "leaves"})  # forms only a spoon mixes


def _cavity_of(world: World, name: str):
    obj = world.objects[name]
    return cavity(obj.kind, obj.size)


def inside(world: World, ids: np.ndarray, container: str, slack: float = 0.002) -> np.ndarray:
    """Mask of the particles ``ids`` inside ``container``'s cavity now."""
    if ids.size == 0 or world.objects[container].kind == "tea_bag":
        return np.zeros(ids.size, dtype=bool)
    pos, rot = world.pose(container)
    return in_cavity(world.data.xpos[ids], pos, rot, _cavity_of(world, container), slack)


def spilled(world: World, ids: np.ndarray) -> np.ndarray:
    """Mask of the particles ``ids`` that are in no container (on the table, the floor, ...).

    A particle heaped in a container's opening (up to :data:`HEAP_HEIGHT` above its cavity)
    still counts as in it.
    """
    out = np.ones(ids.size, dtype=bool)
    if ids.size == 0:
        return out
    points = world.data.xpos[ids]
    for name, obj in world.objects.items():
        if obj.kind == "tea_bag":
            continue
        space = _cavity_of(world, name)
        (cx, cy, cz), (hx, hy, hz) = space.center, space.half_extents
        heaped = type(space)(
            (cx, cy, cz + HEAP_HEIGHT / 2), (hx, hy, hz + HEAP_HEIGHT / 2), space.shape
        )
        pos, rot = world.pose(name)
        out &= ~in_cavity(points, pos, rot, heaped, slack=0.005)
    return out


def held(world: World) -> list[str]:
    """Objects welded to the gripper now."""
    return [n for n in world.objects if world.data.eq_active[grasp_weld_id(world.model, n)]]


def upright(world: World, name: str) -> bool:
    """Whether object ``name``'s z axis is within :data:`UPRIGHT_TILT` of vertical."""
    return world.pose(name)[1][2, 2] >= math.cos(UPRIGHT_TILT)


def in_cup(world: World, name: str, cup: str) -> bool:
    """Whether object ``name`` (a tea bag: its pouch) lies inside ``cup``'s cavity."""
    site = f"{name}/pouch" if world.objects[name].kind == "tea_bag" else None
    point = world.site(site) if site else world.pose(name)[0]
    pos, rot = world.pose(cup)
    return bool(in_cavity(point[None], pos, rot, _cavity_of(world, cup), slack=0.01)[0])


@dataclass
class Trace:
    """A step observer recording the motion evidence of mixing (see the module docstring).

    Args:
        world: The world to watch.
        cup: Simulation name of the cup.
    """

    world: World
    cup: str = "cup"
    stir_turns: float = 0.0
    swirl_turns: float = 0.0
    particle_travel: float = 0.0
    dip_strokes: int = 0
    steep_time: float = 0.0
    foam_time: float = 0.0
    _steps: int = 0
    _last: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        world = self.world
        kinds = {o.kind: n for n, o in world.objects.items()}
        self.spoon = kinds.get("spoon")
        self.bag = kinds.get("tea_bag")
        model = world.model
        self._spoon_body = world.body(self.spoon) if self.spoon else -1
        self._bag_body = world.body(self.bag) if self.bag else -1
        self._water = world.substance_ids(world.catalogue_water)
        sparkling = [
            s
            for (s, _) in world.groups
            if s != world.catalogue_water and world.form_of(s) == "sparkling_liquid"
        ]
        ids = [world.substance_ids(s) for s in sparkling]
        self._sparkling = np.concatenate(ids) if ids else np.zeros(0, dtype=int)
        all_ids = list(world.particle_ids.values())
        self._particles = np.concatenate(all_ids) if all_ids else np.zeros(0, dtype=int)
        self._is_water = np.zeros(model.nbody, dtype=bool)
        self._is_water[self._water] = True
        self._is_sparkling = np.zeros(model.nbody, dtype=bool)
        self._is_sparkling[self._sparkling] = True
        self._dt = model.opt.timestep * SAMPLE_EVERY
        self._dip_low = None
        self._dip_high = None
        self._dip_going_up = False

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Sample every :data:`SAMPLE_EVERY` physics steps."""
        self._steps += 1
        if self._steps % SAMPLE_EVERY:
            return
        world = self.world
        cup_pos, cup_rot = world.pose(self.cup)
        cup_cavity = _cavity_of(world, self.cup)
        last = self._last
        # Particles of the cup in the cup's frame: how far they travel relative to it.
        local = (data.xpos[self._particles] - cup_pos) @ cup_rot
        mask = in_cavity(data.xpos[self._particles], cup_pos, cup_rot, cup_cavity)
        stirring = False
        if self.spoon:
            stirring = self._stir(data, cup_pos, cup_rot, cup_cavity)
        swirling = self._swirl(data, cup_pos, cup_rot)
        if (stirring or swirling) and "local" in last and mask.any():
            moved = np.linalg.norm(local - last["local"], axis=1)[mask & last["mask"]]
            self.particle_travel += float(moved.mean()) if moved.size else 0.0
        last["local"], last["mask"] = local, mask
        if self.bag:
            self._dip(data, cup_pos, cup_cavity)

    def _stir(self, data, cup_pos, cup_rot, cup_cavity) -> bool:
        world = self.world
        pos, rot = world.pose(self.spoon)
        bowl = pos + rot[:, 2] * world.objects[self.spoon].size[2] / 2
        inside_cup = in_cavity(bowl[None], cup_pos, cup_rot, cup_cavity)[0]
        local = cup_rot.T @ (bowl - cup_pos)
        angle = math.atan2(local[1], local[0])
        previous = self._last.get("bowl_angle")
        speed = 0.0
        if "bowl" in self._last:
            speed = np.linalg.norm(bowl - self._last["bowl"]) / self._dt
        self._last["bowl"] = bowl
        self._last["bowl_angle"] = angle if inside_cup else None
        if not inside_cup:
            return False
        if previous is not None and math.hypot(local[0], local[1]) > 0.002:
            self.stir_turns += abs(math.remainder(angle - previous, 2 * math.pi)) / (2 * math.pi)
        if speed > MOVING_SPEED and self._touching(data, self._spoon_body, self._is_sparkling):
            self.foam_time += self._dt
        return True

    def _swirl(self, data, cup_pos, cup_rot) -> bool:
        world = self.world
        held_now = bool(data.eq_active[grasp_weld_id(world.model, self.cup)])
        previous = self._last.get("cup")
        self._last["cup"] = cup_pos
        if not held_now or previous is None or cup_rot[2, 2] < math.cos(UPRIGHT_TILT):
            self._last["heading"] = None
            return False
        velocity = (cup_pos - previous)[:2] / self._dt
        if np.linalg.norm(velocity) < MOVING_SPEED:
            return False
        heading = math.atan2(velocity[1], velocity[0])
        last_heading = self._last.get("heading")
        self._last["heading"] = heading
        if last_heading is not None:
            turn = math.remainder(heading - last_heading, 2 * math.pi)
            if abs(turn) < math.pi / 2:  # a reversal is no turning
                self.swirl_turns += abs(turn) / (2 * math.pi)
        return True

    def _dip(self, data, cup_pos, cup_cavity) -> None:
        world = self.world
        pouch = world.site(f"{self.bag}/pouch")
        if np.linalg.norm(pouch[:2] - cup_pos[:2]) > cup_cavity.half_extents[0]:
            self._dip_low = self._dip_high = None
            return
        if pouch[2] < self._water_level(data, cup_pos, cup_cavity):
            self.steep_time += self._dt
        z = pouch[2]
        if self._dip_low is None:
            self._dip_low = self._dip_high = z
            return
        if self._dip_going_up:
            self._dip_high = max(self._dip_high, z)
            if self._dip_high - z > STROKE_AMPLITUDE:  # turned down again
                self._dip_going_up, self._dip_low = False, z
        else:
            self._dip_low = min(self._dip_low, z)
            if z - self._dip_low > STROKE_AMPLITUDE:  # came up: one stroke
                self.dip_strokes += 1
                self._dip_going_up, self._dip_high = True, z

    def _water_level(self, data, cup_pos, cup_cavity) -> float:
        """Height of the top of the water in the cup (its highest particle's top), m."""
        if self._water.size == 0:
            return -np.inf
        points = data.xpos[self._water]
        _, cup_rot = self.world.pose(self.cup)
        mask = in_cavity(points, cup_pos, cup_rot, cup_cavity)
        if not mask.any():
            return -np.inf
        radius = float(self.world.model.geom_size[self.world.model.body_geomadr[self._water[0]], 0])
        return float(points[mask, 2].max()) + radius

    def _touching(self, data, body: int, flags: np.ndarray) -> bool:
        n = data.ncon
        if n == 0 or body < 0:
            return False
        bodies = self.world.model.geom_bodyid
        b1 = bodies[data.contact.geom1[:n]]
        b2 = bodies[data.contact.geom2[:n]]
        return bool(np.any(((b1 == body) & flags[b2]) | ((b2 == body) & flags[b1])))

    def summary(self) -> dict[str, float]:
        """The recorded evidence, rounded."""
        return {
            "stir_turns": round(self.stir_turns, 2),
            "swirl_turns": round(self.swirl_turns, 2),
            "particle_travel_m": round(self.particle_travel, 3),
            "dip_strokes": self.dip_strokes,
            "steep_time_s": round(self.steep_time, 2),
            "foam_time_s": round(self.foam_time, 2),
        }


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
        if not upright(world, name):
            out.append(f"{name} knocked over")
        elif world.pose(name)[0][2] < TABLE_TOP_Z - 0.05:
            out.append(f"{name} fell off the table")
    return out


__all__ = [
    "LIQUID_FORMS",
    "GoalResult",
    "Trace",
    "check_goal",
    "held",
    "in_cup",
    "inside",
    "spilled",
    "start_counts",
    "upright",
]

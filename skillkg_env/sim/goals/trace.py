"""The goal trace: what the physics did during an execution that a final state cannot show.

:class:`Trace` is a step observer (called after every physics step, sampling every
:data:`SAMPLE_EVERY`): it records how the spoon's bowl circled inside the cup (``stir_turns``),
how the held cup moved round upright (``swirl_turns``), how far the cup's particles travelled
relative to the cup meanwhile (``particle_travel``), the tea bag's up-and-down strokes in the
cup and its time under the water's surface, and how long a moving spoon touched a carbonated
drink. The goal checks (:mod:`skillkg_env.sim.goals.checks`) read it; nothing here looks at
the executed sequence.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from skillkg_env.sim.world.build import World
from skillkg_env.sim.world.cavities import in_cavity
from skillkg_env.sim.world.queries import all_particles, cavity_of
from skillkg_env.sim.world.welds import grasp_weld_id

SAMPLE_EVERY = 10  # physics steps between trace samples
MOVING_SPEED = 0.01  # m/s, below this a held cup or the spoon counts as still
STROKE_AMPLITUDE = 0.015  # m, a stroke of the tea bag counts from this vertical travel
# rad, the judge's upright: a resting object tilted more is knocked over
# (skillkg_env.sim.goals.checks), a held cup tilted more is not being swirled
UPRIGHT_TILT = math.radians(25)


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
        self._particles = all_particles(world)
        self._is_water = np.zeros(model.nbody, dtype=bool)
        self._is_water[self._water] = True
        self._is_sparkling = np.zeros(model.nbody, dtype=bool)
        self._is_sparkling[self._sparkling] = True
        self._dt = model.opt.timestep * SAMPLE_EVERY
        self._cup_weld = grasp_weld_id(model, self.cup)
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
        cup_cavity = cavity_of(world, self.cup)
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
        held_now = bool(data.eq_active[self._cup_weld])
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

"""The goal trace: what the physics did during an execution that a final state cannot show.

:class:`Trace` is a step observer (called after every physics step, sampling every
:data:`SAMPLE_EVERY`). It records, from the state alone:

* **arrivals**: when a particle first comes into the cup (or its opening); the last one is
  the last ingredient going in, water included (:attr:`Trace.last_arrival_s`);
* **mixing since the last arrival**: each particle's net turn about the cup's axis in the
  cup's frame (:attr:`Trace.rotation`, revolutions; the mean over the particles in the cup
  is :meth:`Trace.mixing`). Stirring and swirling set the content turning about the axis;
  carrying, tipping or setting the cup down only slosh it back and forth, and a new
  ingredient resets the count (a stir before the water does not mix the drink). The same
  measure judges a stirred, a swirled, a liquid and a solid content;
* **steeping**: the integral over time of the share of a bag's pouch below the water's
  surface while it is in the cup (:attr:`Trace.steep_s`, seconds of full immersion);
* **spoonfuls**: how many particles of each substance the scoop pinned in the spoon's bowl as
  it left the stock (:attr:`Trace.lifted`, the last spoonful per substance);
* the tools' motions, as evidence: the spoon's bowl's turns inside the cup (``stir_turns``),
  the held cup's turns upright (``swirl_turns``), the time a moving spoon touched a carbonated
  substance (``foam_time``, read by a declared rule of :mod:`skillkg_env.sim.goals.checks`).

Nothing here looks at the executed sequence; the goal checks read it
(:mod:`skillkg_env.sim.goals.checks`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from skillkg_env.sim.world.build import World
from skillkg_env.sim.world.cavities import in_cavity
from skillkg_env.sim.world.queries import HEAP_HEIGHT, HEAP_SLACK, all_particles, cavity_of
from skillkg_env.sim.world.welds import grasp_weld_id, pin_weld_ids

SAMPLE_EVERY = 10  # physics steps between trace samples
MOVING_SPEED = 0.01  # m/s, below this a held cup or the spoon counts as still
AXIS_RADIUS = 0.004  # m, a particle this close to the cup's axis has no defined turn
# m/s, mean speed of the cup's particles relative to the cup above which the content is being
# agitated (the still content of a carried cup jitters at a few mm/s)
AGITATED_SPEED = 0.02
# rad, the judge's upright: a resting object tilted more is knocked over
# (skillkg_env.sim.goals.checks), a held cup tilted more is not being swirled
UPRIGHT_TILT = math.radians(25)


@dataclass
class Trace:
    """A step observer recording the physical evidence of the goal (see the module docstring).

    Args:
        world: The world to watch.
        cup: Simulation name of the cup.
    """

    world: World
    cup: str = "cup"
    stir_turns: float = 0.0
    swirl_turns: float = 0.0
    steep_s: float = 0.0
    foam_time: float = 0.0
    agitation_s: float = 0.0
    last_arrival_s: float = 0.0
    arrivals: int = 0
    lifted: dict[str, int] = field(default_factory=dict)
    _steps: int = 0
    _last: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        world = self.world
        model = world.model
        kinds = {o.kind: n for n, o in world.objects.items()}
        self.spoon = kinds.get("spoon")
        self.bag = kinds.get("bag")
        self._spoon_body = world.body(self.spoon) if self.spoon else -1
        self._water = world.substance_ids(world.catalogue_water)
        carbonated = [world.substance_ids(s) for s in sorted(world.carbonated)]
        self._carbonated = np.zeros(model.nbody, dtype=bool)
        for ids in carbonated:
            self._carbonated[ids] = True
        self._particles = all_particles(world)
        self._substance = np.full(self._particles.size, "", dtype=object)
        for (substance, _), ids in world.particle_ids.items():
            self._substance[np.isin(self._particles, ids)] = substance
        self._pins = {}  # substance -> pin weld ids of the spoon on its particles
        if self.spoon:
            pins = pin_weld_ids(model, self.spoon)
            for substance in set(self._substance):
                ids = world.substance_ids(substance)
                welds = [pins[int(b)] for b in ids if int(b) in pins]
                if welds:
                    self._pins[substance] = np.array(welds, dtype=int)
        self._dt = model.opt.timestep * SAMPLE_EVERY
        self._cup_weld = grasp_weld_id(model, self.cup)
        self._cup_cavity = cavity_of(world, self.cup)
        self._cup_opening = self._cup_cavity.heaped(HEAP_HEIGHT)
        self._spoon_cavity = cavity_of(world, self.spoon) if self.spoon else None
        self._seen = np.zeros(self._particles.size, dtype=bool)  # has been in the cup
        self.rotation = np.zeros(self._particles.size)  # rev, net turn since the last arrival
        self._angle: np.ndarray | None = None
        self._pinned = dict.fromkeys(self._pins, 0)
        self._prev_local = self._prev_inside = None
        if self.bag:
            pouch = model.geom(f"{self.bag}/pouch")
            self._pouch_geom, self._pouch_half = pouch.id, model.geom_size[pouch.id].copy()

    # ------------------------------------------------------------------ sampling
    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Sample every :data:`SAMPLE_EVERY` physics steps."""
        self._steps += 1
        if self._steps % SAMPLE_EVERY:
            return
        cup_pos, cup_rot = self.world.pose(self.cup)
        if self._particles.size:
            self._content(data, cup_pos, cup_rot)
        if self.spoon:
            self._stir(data, cup_pos, cup_rot)
            self._spoonfuls(data)
        self._swirl(data, cup_pos, cup_rot)
        if self.bag:
            self._steep(data, cup_pos, cup_rot)

    def _content(self, data: mujoco.MjData, cup_pos: np.ndarray, cup_rot: np.ndarray) -> None:
        """Arrivals, and each particle's turn about the cup's axis since the last one."""
        points = data.xpos[self._particles]
        opening = in_cavity(points, cup_pos, cup_rot, self._cup_opening, HEAP_SLACK)
        new = opening & ~self._seen
        if new.any():
            if self._steps > SAMPLE_EVERY:  # what is in the cup at the start arrived before
                self.arrivals += int(new.sum())
                self.last_arrival_s = float(data.time)
                self.rotation[:] = 0.0
                self.agitation_s = 0.0
            self._seen |= new
        local = (points - cup_pos) @ cup_rot
        angle = np.arctan2(local[:, 1], local[:, 0])
        inside = in_cavity(points, cup_pos, cup_rot, self._cup_cavity)
        steady = inside & (np.hypot(local[:, 0], local[:, 1]) > AXIS_RADIUS)
        if self._angle is not None:
            turn = np.remainder(angle - self._angle + math.pi, 2 * math.pi) - math.pi
            self.rotation += np.where(steady & self._was_steady, turn, 0.0) / (2 * math.pi)
        self._angle, self._was_steady = angle, steady
        self._inside = inside
        if self._prev_local is not None and self._acting(data, cup_pos, cup_rot):
            both = inside & self._prev_inside
            if both.any():
                moved = np.linalg.norm(local - self._prev_local, axis=1)[both]
                if float(moved.mean()) / self._dt > AGITATED_SPEED:
                    self.agitation_s += self._dt
        self._prev_local, self._prev_inside = local, inside

    def _acting(self, data: mujoco.MjData, cup_pos: np.ndarray, cup_rot: np.ndarray) -> bool:
        """Whether something acts on the content: the cup held, or the spoon's bowl in it."""
        if data.eq_active[self._cup_weld]:
            return True
        if not self.spoon:
            return False
        pos, rot = self.world.pose(self.spoon)
        bowl = pos + rot[:, 2] * self.world.objects[self.spoon].size[2] / 2
        return bool(in_cavity(bowl[None], cup_pos, cup_rot, self._cup_cavity)[0])

    def _stir(self, data: mujoco.MjData, cup_pos: np.ndarray, cup_rot: np.ndarray) -> None:
        """The spoon's bowl's turns inside the cup, and a moving spoon touching carbonation."""
        world = self.world
        pos, rot = world.pose(self.spoon)
        bowl = pos + rot[:, 2] * world.objects[self.spoon].size[2] / 2
        inside_cup = in_cavity(bowl[None], cup_pos, cup_rot, self._cup_cavity)[0]
        local = cup_rot.T @ (bowl - cup_pos)
        angle = math.atan2(local[1], local[0])
        previous = self._last.get("bowl_angle")
        speed = 0.0
        if "bowl" in self._last:
            speed = np.linalg.norm(bowl - self._last["bowl"]) / self._dt
        self._last["bowl"] = bowl
        self._last["bowl_angle"] = angle if inside_cup else None
        if not inside_cup:
            return
        if previous is not None and math.hypot(local[0], local[1]) > 0.002:
            self.stir_turns += abs(math.remainder(angle - previous, 2 * math.pi)) / (2 * math.pi)
        if speed > MOVING_SPEED and self._touching(data, self._spoon_body, self._carbonated):
            self.foam_time += self._dt

    def _spoonfuls(self, data: mujoco.MjData) -> None:
        """A spoonful lifted: the spoon's pins on a substance's particles going from none."""
        for substance, welds in self._pins.items():
            engaged = int(np.count_nonzero(data.eq_active[welds]))
            if engaged and not self._pinned[substance]:
                self.lifted[substance] = engaged
            self._pinned[substance] = engaged

    def _swirl(self, data: mujoco.MjData, cup_pos: np.ndarray, cup_rot: np.ndarray) -> None:
        held_now = bool(data.eq_active[self._cup_weld])
        previous = self._last.get("cup")
        self._last["cup"] = cup_pos
        if not held_now or previous is None or cup_rot[2, 2] < math.cos(UPRIGHT_TILT):
            self._last["heading"] = None
            return
        velocity = (cup_pos - previous)[:2] / self._dt
        if np.linalg.norm(velocity) < MOVING_SPEED:
            return
        heading = math.atan2(velocity[1], velocity[0])
        last_heading = self._last.get("heading")
        self._last["heading"] = heading
        if last_heading is not None:
            turn = math.remainder(heading - last_heading, 2 * math.pi)
            if abs(turn) < math.pi / 2:  # a reversal is no turning
                self.swirl_turns += abs(turn) / (2 * math.pi)

    def _steep(self, data: mujoco.MjData, cup_pos: np.ndarray, cup_rot: np.ndarray) -> None:
        """The share of the pouch below the water's surface, integrated while it is in the cup."""
        centre = data.geom_xpos[self._pouch_geom]
        if not in_cavity(centre[None], cup_pos, cup_rot, self._cup_cavity)[0]:
            return
        level = self.water_level(data, cup_pos, cup_rot)
        if not math.isfinite(level):
            return
        rotation = data.geom_xmat[self._pouch_geom].reshape(3, 3)
        half_height = float(np.abs(rotation[2]) @ self._pouch_half)  # m, its vertical extent
        low = centre[2] - half_height
        share = np.clip((level - low) / (2 * half_height), 0.0, 1.0)
        self.steep_s += float(share) * self._dt

    def water_level(self, data: mujoco.MjData, cup_pos: np.ndarray, cup_rot: np.ndarray) -> float:
        """Height of the top of the water in the cup (its highest particle's top), m."""
        if self._water.size == 0:
            return -np.inf
        points = data.xpos[self._water]
        mask = in_cavity(points, cup_pos, cup_rot, self._cup_cavity)
        if not mask.any():
            return -np.inf
        radius = float(self.world.model.geom_size[self.world.model.body_geomadr[self._water[0]], 0])
        return float(points[mask, 2].max()) + radius

    def _touching(self, data: mujoco.MjData, body: int, flags: np.ndarray) -> bool:
        n = data.ncon
        if n == 0 or body < 0:
            return False
        bodies = self.world.model.geom_bodyid
        b1 = bodies[data.contact.geom1[:n]]
        b2 = bodies[data.contact.geom2[:n]]
        return bool(np.any(((b1 == body) & flags[b2]) | ((b2 == body) & flags[b1])))

    # ------------------------------------------------------------------ reading
    def mixing(self) -> float:
        """The content's mixing since the last arrival, revolutions.

        The mean net turn about the cup's axis of the particles in the cup now (0 with none).
        """
        inside = getattr(self, "_inside", None)
        if inside is None or not inside.any():
            return 0.0
        return float(np.mean(np.abs(self.rotation[inside])))

    def summary(self) -> dict[str, object]:
        """The recorded evidence, rounded."""
        return {
            "agitation_s": round(self.agitation_s, 2),
            "rotation_rev": round(self.mixing(), 3),
            "last_arrival_s": round(self.last_arrival_s, 2),
            "arrivals": self.arrivals,
            "steep_s": round(self.steep_s, 2),
            "lifted": dict(sorted(self.lifted.items())),
            "stir_turns": round(self.stir_turns, 2),
            "swirl_turns": round(self.swirl_turns, 2),
            "foam_time_s": round(self.foam_time, 2),
        }

"""A task's physical world, built from the make-drink catalogue.

:func:`build_world` turns a template into a MuJoCo scene: the cup at the production area, the
kettle (with water) at material area 2, the spoon at the stirring area and the task's beverage
in its packaging at material area 1, each placed by the task's *symbolic* initial state
(:func:`kg.makedrink.rules.initial_state`), so a Stir task starts with the drink already in
the cup, as its ``prepare`` parts say: ``at(x, area)`` puts ``x`` on the area, ``at(bag, cup)``
drops the tea bag into the cup, ``contains(c, s)`` fills ``c`` with particles of ``s``.

Simulation proxies (the catalogue keeps the real values; the choices are made in
:mod:`~skillkg_env.sim.world.layout` and :mod:`~skillkg_env.sim.world.models`):

* **Particles** keep the catalogue's volume of a dose but are coarser: a particle has at
  least ``MIN_RADIUS`` (5 mm for dry forms, 6 mm for liquids) and the count is
  ``round(n (r / r_sim)^3)`` (80 liquid particles of 4 mm become 24 of 6 mm; 40 powder clumps
  of 3 mm become 9 of 5 mm). A form's ``phase`` (catalogue) makes them ``powder`` or
  ``liquid`` particles. A particle's spin is damped (``SPIN_TIME``): a frictionless sphere
  would spin, and stay awake, for ever.
* **Packages** are built from their packaging's container model in the catalogue
  (:mod:`~skillkg_env.sim.world.packages`).
* **Stock containers** (``scoopable``: the ones a dose is scooped from) are full: under two
  layers of loose 4 mm particles (``STOCK_RADIUS``; the top layer half filled, so a spoon can
  dig) the content is a solid plug of its colour. A stock's serving in a prepared cup is
  ``SPOONFUL`` particles.
* **Thin boxes** (a sachet) are simulated thicker than two particles (a 6 mm sachet cannot
  hold 10 mm particles).
* **Bags** (tea bags) lie flat (``TEA_BAG_SIZE``) with a stiff string standing up to their tag (a
  real bag is lifted and dipped by its string; a rigid model needs the tag above the cup's
  rim to be grasped); the pouch is porous: liquid particles pass through it.
* Light objects (the spoon, tea bags) get rotational armature (``LIGHT_ARMATURE``): welded
  to the gripper, a 20 g spoon's tiny rotational inertia otherwise diverges.
* The package's catalogue mass is the full package: the empty container gets the catalogue
  mass minus its particles, at least ``MIN_EMPTY_MASS_FRACTION`` of it.
* The scene runs MuJoCo's conjugate-gradient solver (:data:`SOLVER`); primitives that press a
  tool into packed particles switch to Newton while they do.

Per-trial randomisation (:class:`~skillkg_env.sim.world.randomization.Randomization`) comes
from the seed only: each object's offset
from its area centre and its yaw, its mass and friction, and a fixed perception error per object
that the robot sees on every position it reads (:meth:`World.perceived_position`). A
template's scene is composed and compiled once per process at the nominal placements; a trial
copies it and moves the objects (with their content) in the ``home`` keyframe. The compiled
scenes are kept in a least-recently-used cache of ``BASE_CACHE_SIZE`` templates, so a long run
over many catalogues (novel-object catalogues, a soak) holds a bounded number of them.
"""

from __future__ import annotations

import copy
import math
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass, field

import mujoco
import numpy as np

from kg.makedrink.model import Beverage, Catalogue, Template
from skillkg_env.sim.frames import yaw_quat, yaw_rotation
from skillkg_env.sim.naming import PARTICLE_TAG
from skillkg_env.sim.robot.model import RobotIndex
from skillkg_env.sim.world.layout import (
    Layout,
    ParticleGroup,
    SimObject,
    layout_of,
    stock_floors,
)
from skillkg_env.sim.world.models import add_pin_welds, fill, object_specs
from skillkg_env.sim.world.randomization import (
    Randomization,
    draw_perception,
    draw_placements,
    randomize_dynamics,
)
from skillkg_env.sim.world.scene import (
    AREAS,
    Placement,
    add_home_key,
    build_scene,
    compile_scene,
    object_body_id,
    particle_body_ids,
)

# The constraint solver: conjugate gradient runs particle-heavy states (a carried can of liquid)
# about twice as fast as Newton at the platform's 2 ms step and 30 iterations.
SOLVER = mujoco.mjtSolver.mjSOL_CG
SPIN_TIME = 0.5  # s, time constant of the damping of a particle's spin
LIQUID_BITS = (2, 3)  # contype, conaffinity of liquid particles where there is a tea bag
POUCH_BITS = (4, 5)  # of a tea bag's pouch: no contact with liquid particles
LIGHT_MASS = 0.1  # kg, objects lighter than this get rotational armature
LIGHT_ARMATURE = 1e-4  # kg m^2
SETTLE_TIME = 1.5  # s, a prepared cup with a dropped-in tea bag settles this long
# Nominal yaw of each kind at its area, rad: the spoon's handle and the kettle's handle point
# back toward the robot (the spoon's handle lies along its +x, the kettle's along -x).
NOMINAL_YAW = {"spoon": math.pi, "kettle": 0.0}


@dataclass
class World:
    """A compiled task world and what the robot and the goal checks need to know about it.

    Attributes:
        template: The task.
        beverage: The task's (first) beverage.
        model: The compiled model (grasp and pin welds write into ``eq_data``).
        data: The live state.
        index: The robot's ids.
        objects: By simulation name.
        entities: Entity name to simulation name (objects and areas).
        groups: Particle groups by ``(substance, owner)``.
        particle_ids: Body ids of each group's particles, same keys.
        doses: Particles of each substance one serving is made of (``water.o`` and the
            beverage; a stock container's serving is :data:`SPOONFUL` particles).
        perception_error: Fixed error added to each object's position when the robot reads it.
        seed: The trial seed.
        catalogue_water: The water entity (``water.o``).
        carbonated: The substances whose form the catalogue declares carbonated.
        stock_floor: Height of each stock container's plug top in its own frame, m.
    """

    template: Template
    beverage: Beverage
    model: mujoco.MjModel
    data: mujoco.MjData
    index: RobotIndex
    objects: dict[str, SimObject]
    entities: dict[str, str]
    groups: dict[tuple[str, str], ParticleGroup]
    particle_ids: dict[tuple[str, str], np.ndarray]
    doses: dict[str, int]
    perception_error: dict[str, np.ndarray] = field(default_factory=dict)
    seed: int | None = None
    catalogue_water: str = "water.o"
    carbonated: frozenset[str] = frozenset()
    stock_floor: dict[str, float] = field(default_factory=dict)

    def body(self, name: str) -> int:
        """Free body id of object ``name``."""
        return object_body_id(self.model, name)

    def pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """True world position (3,) and rotation (3, 3) of object ``name``'s base frame."""
        body = self.body(name)
        return self.data.xpos[body].copy(), self.data.xmat[body].reshape(3, 3).copy()

    def perceived_position(self, name: str) -> np.ndarray:
        """Object ``name``'s base position as the robot is told it (with perception error)."""
        return self.pose(name)[0] + self.perception_error.get(name, np.zeros(3))

    def site(self, name: str) -> np.ndarray:
        """World position of a site (e.g. ``cup/mouth``)."""
        return self.data.site_xpos[self.model.site(name).id].copy()

    def perceived_site(self, name: str, site: str) -> np.ndarray:
        """Object ``name``'s site (e.g. ``mouth``) as the robot is told it (perception error)."""
        return self.site(f"{name}/{site}") + self.perception_error.get(name, 0.0)

    def substance_ids(self, substance: str) -> np.ndarray:
        """Body ids of every particle of ``substance`` (whatever container it started in)."""
        ids = [ids for (sub, _), ids in self.particle_ids.items() if sub == substance]
        return np.concatenate(ids) if ids else np.zeros(0, dtype=int)

    def sim_name(self, entity: str) -> str:
        """The simulation name of an entity (object or area).

        Raises:
            KeyError: If the entity is not part of this world.
        """
        if entity not in self.entities:
            raise KeyError(f"{entity!r} is not in the world of {self.template.key}")
        return self.entities[entity]


def _damp_spin(model: mujoco.MjModel) -> None:
    """Damp the particles' rotation: a frictionless sphere would spin for ever and never sleep.

    Only the three rotational degrees of freedom of each particle's free joint are damped, with
    a time constant of :data:`SPIN_TIME` (damping = rotational inertia / time), which does not
    touch how the particles slide, fall or pour, and barely how they roll.
    """
    for body in particle_body_ids(model):
        dof = model.body_dofadr[body]
        model.dof_damping[dof + 3 : dof + 6] = model.body_inertia[body] / SPIN_TIME


def _steady_light_objects(model: mujoco.MjModel, layout: Layout) -> None:
    """Give light objects' rotations :data:`LIGHT_ARMATURE`.

    A 20 g spoon has a rotational inertia of ~1e-6 kg m^2 about its handle; welded to the
    gripper 10 cm from its bowl, the stiff grasp weld then makes its rotation diverge. The
    armature (a numerical inertia, a few times the spoon's own about its other axes) keeps it
    steady and changes nothing visible in how it is carried.
    """
    for name in layout.objects:
        body = object_body_id(model, name)
        if model.body_mass[body] < LIGHT_MASS:
            dof = model.body_dofadr[body]
            model.dof_armature[dof + 3 : dof + 6] = LIGHT_ARMATURE


def _porous_tea_bags(model: mujoco.MjModel, layout: Layout) -> None:
    """Let liquid particles pass through tea bags' pouches (a bag is porous; it steeps).

    Collision bits: ordinary geoms have contype = conaffinity = 1; liquid particles get
    (:data:`LIQUID_BITS`) and pouches (:data:`POUCH_BITS`) such that both still collide with
    everything else (and liquid with liquid) but never with each other.
    """
    bags = [n for n, o in layout.objects.items() if o.kind == "bag"]
    if not bags:
        return
    liquid = {g.prefix for g in layout.groups if g.spec.phase == "liquid"}
    for geom in range(model.ngeom):
        name = model.geom(geom).name
        if any(name == f"{bag}/pouch" for bag in bags):
            model.geom_contype[geom], model.geom_conaffinity[geom] = POUCH_BITS
        elif any(name.startswith(f"{prefix}{PARTICLE_TAG}") for prefix in liquid):
            model.geom_contype[geom], model.geom_conaffinity[geom] = LIQUID_BITS


def _drop_into_hosts(world: World, placements: Mapping[str, Placement]) -> None:
    """Drop every object that starts inside another (a tea bag) into it, and let it settle."""
    model, data = world.model, world.data
    dropped = False
    for name, obj in world.objects.items():
        if obj.host is None:
            continue
        mouth = world.site(f"{obj.host}/mouth")
        yaw = placements[name][1]
        joint = model.body_jntadr[world.body(name)]
        adr = model.jnt_qposadr[joint]
        data.qpos[adr : adr + 3] = mouth + np.array([0.0, 0.0, 0.02])
        data.qpos[adr + 3 : adr + 7] = yaw_quat(yaw)
        dropped = True
    if dropped:
        mujoco.mj_forward(model, data)
        for _ in range(round(SETTLE_TIME / model.opt.timestep)):
            mujoco.mj_step(model, data)
        data.time = 0.0


@dataclass(frozen=True)
class _Base:
    """A template's compiled world at the nominal placements (cached per process)."""

    model: mujoco.MjModel
    layout: Layout
    owned: dict[str, list[ParticleGroup]]
    yaws: dict[str, float]


BASE_CACHE_SIZE = 8  # compiled template scenes kept per process (~6 MB each; a miss: ~0.3 s CPU)
_BASES: OrderedDict[tuple[str, str], _Base] = OrderedDict()


def _base(catalogue: Catalogue, template: Template) -> _Base:
    """Compose and compile the template's scene once, every object at its area's centre."""
    key = (str(catalogue.path), template.key)
    if key in _BASES:
        _BASES.move_to_end(key)
        return _BASES[key]
    layout = layout_of(catalogue, template)
    yaws = {name: NOMINAL_YAW.get(obj.kind, 0.0) for name, obj in layout.objects.items()}
    placements = {name: ((0.0, 0.0), yaw) for name, yaw in yaws.items()}
    owned: dict[str, list[ParticleGroup]] = {}
    for group in layout.groups:
        owned.setdefault(group.owner, []).append(group)
    specs = object_specs(layout, placements, owned)
    root = build_scene(specs)
    for name, groups in owned.items():
        fill(root, layout.objects[name], groups, placements[name], layout.rgba[name])
    add_pin_welds(root, layout)
    add_home_key(root)
    model = compile_scene(root)
    model.opt.solver = SOLVER
    _damp_spin(model)
    _steady_light_objects(model, layout)
    _porous_tea_bags(model, layout)
    for name, obj in layout.objects.items():
        if obj.area is None:  # dropped in later: it must start awake
            tree = model.body_treeid[object_body_id(model, name)]
            model.tree_sleep_policy[tree] = mujoco.mjtSleepPolicy.mjSLEEP_AUTO_ALLOWED
    _BASES[key] = base = _Base(model, layout, owned, yaws)
    while len(_BASES) > BASE_CACHE_SIZE:
        _BASES.popitem(last=False)
    return base


def build_world(
    catalogue: Catalogue,
    template: str | Template,
    seed: int | None = None,
    randomization: Randomization | None = None,
) -> World:
    """Build the physical world of a task (see the module docstring).

    The scene is composed and compiled once per template and process (every object at its
    area's centre); each trial copies it and moves the objects, with their particles, to the
    trial's randomised poses in the ``home`` keyframe.

    Args:
        catalogue: The make-drink knowledge.
        template: The task (key, entity name or template).
        seed: Seed of the per-trial randomisation; ``None`` is seed 0.
        randomization: The ranges (default :class:`Randomization`; :data:`NOMINAL` for none).

    Returns:
        The world at its start: the arm at home, every object at rest.
    """
    tpl = template if isinstance(template, Template) else catalogue.template(template)
    ranges = randomization or Randomization()
    rng = np.random.default_rng(0 if seed is None else seed)
    base = _base(catalogue, tpl)
    layout = base.layout
    placements = draw_placements(ranges, base.yaws, rng)
    model = copy.deepcopy(base.model)
    ids = {(g.substance, g.owner): particle_body_ids(model, g.prefix) for g in layout.groups}
    _place(model, base, placements, ids)
    randomize_dynamics(model, layout.objects, ranges, rng)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    perception = draw_perception(ranges, layout.objects, rng)
    world = World(
        template=tpl,
        beverage=catalogue.beverage(tpl.beverages[0]),
        model=model,
        data=data,
        index=RobotIndex.from_model(model),
        objects=dict(layout.objects),
        entities={
            **{o.entity: n for n, o in layout.objects.items()},
            **{f"{a}.l": a for a in AREAS},
        },
        groups={(g.substance, g.owner): g for g in layout.groups},
        particle_ids=ids,
        doses=dict(layout.doses),
        perception_error=perception,
        seed=seed,
        catalogue_water=catalogue.placeholders.get("water", "water.o"),
        carbonated=frozenset(
            f"{b}.o"
            for b in tpl.beverages
            if catalogue.forms[catalogue.beverage(b).form].carbonated
        ),
        stock_floor=stock_floors(layout, base.owned),
    )
    _drop_into_hosts(world, placements)
    return world


def _place(
    model: mujoco.MjModel,
    base: _Base,
    placements: Mapping[str, Placement],
    ids: Mapping[tuple[str, str], np.ndarray],
) -> None:
    """Move each object, with the particles it holds, to the trial's pose in ``home``.

    From its nominal pose in the keyframe: a shift on the table and a turn about the vertical.
    """
    qpos = model.key_qpos[model.key("home").id]
    for name, ((dx, dy), yaw) in placements.items():
        body = object_body_id(model, name)
        adr = model.jnt_qposadr[model.body_jntadr[body]]
        origin = qpos[adr : adr + 3].copy()
        rotation = yaw_rotation(yaw - base.yaws[name])
        shifted = origin + np.array([dx, dy, 0.0])
        qpos[adr : adr + 3] = shifted
        qpos[adr + 3 : adr + 7] = yaw_quat(yaw)
        for (_, owner), bodies in ids.items():
            if owner != name:
                continue
            for particle in bodies:
                padr = model.jnt_qposadr[model.body_jntadr[particle]]
                qpos[padr : padr + 3] = rotation @ (qpos[padr : padr + 3] - origin) + shifted

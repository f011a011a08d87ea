"""From the catalogue to the simulation: which objects, where, holding which particles.

The catalogue keeps the real values; the simulation proxies are chosen here (see
:mod:`skillkg_env.sim.world.build` for the list): coarser particles of the same dose volume, thicker
sachets, tea bags lying flat on a stiff string, full stock containers (a solid plug under a
few layers of loose particles, finer than a dose's). :func:`layout_of` reads a template's
symbolic initial state into a :class:`Layout`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from kg.errors import DataFormatError
from kg.makedrink.containers import Container
from kg.makedrink.fields import COLOURS
from kg.makedrink.model import Beverage, Catalogue, Template
from kg.makedrink.rules import initial_state
from skillkg_env.sim.world.cavities import Cavity, cavity
from skillkg_env.sim.world.packages import TEA_BAG_SIZE
from skillkg_env.sim.world.particles import PARTICLE_GAP, ParticleSpec, pack

MIN_RADIUS = {"liquid": 0.006, "powder": 0.005}  # m, smallest simulated particle per phase
DENSITY = {"liquid": 1000.0, "powder": 400.0}  # kg/m^3
BOX_CLEARANCE = 0.002  # m, a thin box's inside beyond two particle radii (it is thickened)
STOCK_LAYERS = 2  # layers of loose particles on top of a stock container's plug
STOCK_RADIUS = 0.004  # m, particles of a stock container (and of a spoonful of it)
STOCK_TOP_FILL = 0.5  # share of the top loose layer filled (from the centre): room to dig
STOCK_HEADROOM = 0.002  # m, from the top of the loose particles to the cavity top
MIN_EMPTY_MASS_FRACTION = 0.2  # the empty package keeps at least this share of its mass
WATER_RGBA = (0.45, 0.65, 0.95, 1.0)
SPOONFUL = 4  # particles, the serving a stock container's dose is (one spoonful)


@dataclass(frozen=True)
class SimObject:
    """One object of a world.

    Attributes:
        entity: Its knowledge-graph entity, e.g. ``cup.o`` or ``coffee_a.o``.
        name: Its simulation name (the entity without suffix), e.g. ``cup``.
        kind: A tool's kind (``cup``, ``kettle``, ``spoon``) or a package's container body
            (``cylinder``, ``box``, ``bag``).
        size: The simulated extents, m (see :mod:`skillkg_env.sim.world.objects`).
        area: Area it starts on, or ``None`` when it starts inside another object.
        host: Simulation name of the object it starts inside (a tea bag in the cup), if any.
        container: A package's container model (``None`` for a tool).
    """

    entity: str
    name: str
    kind: str
    size: tuple[float, float, float]
    area: str | None
    host: str | None = None
    container: Container | None = None

    @property
    def holds_particles(self) -> bool:
        """Whether its content is simulated as particles.

        A tool's is, and a package's that is loose or a stock; a bag's leaves stay in it.
        """
        return self.container is None or self.container.tippable or self.container.scoopable


@dataclass(frozen=True)
class ParticleGroup:
    """Particles of one substance that start in one container.

    Attributes:
        substance: The substance entity (``water.o`` or a beverage entity).
        owner: Simulation name of the container they start in.
        spec: Count, radius, colour, phase, density.
        stock: True for the loose top of a stock container (scoopable, never a dose).
    """

    substance: str
    owner: str
    spec: ParticleSpec
    stock: bool = False

    @property
    def prefix(self) -> str:
        """Body name prefix of the group's particles."""
        return f"{self.owner}_{_substance_tag(self.substance)}"


def _substance_tag(entity: str) -> str:
    return entity.split(".")[0]


def _rgba(value: object, default: tuple[float, float, float, float]) -> tuple[float, ...]:
    if isinstance(value, str):
        return COLOURS.get(value, default)
    if isinstance(value, list | tuple) and len(value) == 4:
        return tuple(float(v) for v in value)
    return default


def container_of(catalogue: Catalogue, beverage: Beverage) -> Container:
    """The container model of the beverage's packaging.

    Raises:
        DataFormatError: If its packaging has none, naming the entry and field.
    """
    container = catalogue.packagings[beverage.packaging].container
    if container is None:
        raise DataFormatError(
            catalogue.path,
            f"field 'container': packaging {beverage.packaging!r} (of beverage "
            f"{beverage.key!r}) has no container model; add a [packagings."
            f'{beverage.packaging}.container] table (body = "cylinder", "box" or "bag", ...)',
            entry=f"packagings.{beverage.packaging}",
        )
    return container


def sim_size(beverage: Beverage, container: Container, radius: float) -> tuple[float, float, float]:
    """The simulated extents: a bag lies flat; a thin box is thickened to hold its particles."""
    x, y, z = beverage.size
    if container.body == "bag":
        return TEA_BAG_SIZE
    if container.body == "box" and container.tippable:
        return (x, max(y, 2 * radius + 2 * container.wall + BOX_CLEARANCE), z)
    return (x, y, z)


def _layer_capacity(cavity: Cavity, radius: float) -> int:
    """Particles of ``radius`` in one layer of ``cavity`` (as :func:`pack` lays them)."""
    half = (*cavity.half_extents[:2], radius + 0.001)  # m, room for exactly one layer
    one = Cavity(cavity.center, half, cavity.shape)
    count = 0
    while True:
        try:
            pack(one, count + 1, radius)
        except ValueError:
            return count
        count += 1


@dataclass(frozen=True)
class Stock:
    """A stock container's plug and the cavity left above it for loose particles."""

    plug_half_height: float
    plug_center_z: float
    radius: float
    loose: Cavity
    count: int


def stock_geometry(obj: SimObject, radius: float) -> Stock:
    """The plug and the loose layers of a full stock container ``obj``.

    Raises:
        ValueError: If the container is too shallow for :data:`STOCK_LAYERS` layers.
    """
    kind, size = obj.kind, obj.size
    space = cavity(kind, size, obj.container)
    cz, hz = space.center[2], space.half_extents[2]
    top = cz + hz - STOCK_HEADROOM
    gap = PARTICLE_GAP  # m, the packing clearance of pack
    loose_height = STOCK_LAYERS * (2 * radius + gap) + 2 * gap + 0.0002
    plug_top = top - loose_height
    bottom = cz - hz
    if plug_top <= bottom:
        raise ValueError(
            f"{obj.name}: a {kind} of size {size} m is too shallow for {STOCK_LAYERS} layers of "
            f"{radius} m particles over a plug"
        )
    r_in = space.half_extents[0]
    loose = Cavity((0.0, 0.0, (plug_top + top) / 2), (r_in, r_in, loose_height / 2), space.shape)
    layer = _layer_capacity(loose, radius)
    count = (STOCK_LAYERS - 1) * layer + math.ceil(STOCK_TOP_FILL * layer)
    return Stock((plug_top - bottom) / 2, (plug_top + bottom) / 2, r_in - 0.0005, loose, count)


@dataclass(frozen=True)
class Layout:
    """What the symbolic initial state says, in simulation terms.

    Attributes:
        objects: By simulation name.
        rgba: Each object's colour.
        masses: Each object's catalogue mass (the full package), kg.
        groups: The particle groups, by container.
        doses: Particles of one serving of each substance.
    """

    objects: dict[str, SimObject]
    rgba: dict[str, tuple[float, ...]]
    masses: dict[str, float]
    groups: list[ParticleGroup]
    doses: dict[str, int]


def layout_of(catalogue: Catalogue, template: Template) -> Layout:
    """Read a template's symbolic initial state into a layout (see the module docstring)."""
    state = initial_state(catalogue, template)
    place = {f[1]: f[2] for f in state.facts if f[0] == "at"}
    names = catalogue.placeholders
    tools = {names[k]: k for k in ("cup", "kettle", "spoon") if k in names}
    water = names.get("water", "water.o")
    sim_objects, rgba, masses = {}, {}, {}
    radius: dict[str, float] = {}
    for entity in [*tools, *(f"{b}.o" for b in template.beverages)]:
        name = entity.split(".")[0]
        where = place.get(entity)
        area = where.split(".")[0] if where is not None and where.endswith(".l") else None
        host = where.split(".")[0] if where is not None and where.endswith(".o") else None
        container = None
        if entity in tools:
            props = catalogue.objects[entity].properties
            kind, size = tools[entity], tuple(float(v) for v in props["size"])
            rgba[name] = _rgba(props.get("colour"), COLOURS["white"])
            masses[name] = float(props["mass"])
        else:
            beverage = catalogue.beverage(entity)
            container = container_of(catalogue, beverage)
            spec = particle_spec(catalogue, entity, beverage.colour)
            radius[entity] = spec.radius
            kind, size = container.body, sim_size(beverage, container, spec.radius)
            rgba[name], masses[name] = beverage.colour, beverage.mass
        sim_objects[name] = SimObject(entity, name, kind, size, area, host, container)
    groups, doses = [], {}
    for fact in sorted(f for f in state.facts if f[0] == "contains"):
        container, substance = fact[1].split(".")[0], fact[2]
        holder = sim_objects.get(container)
        if holder is None or not holder.holds_particles or substance not in (water, *radius):
            continue  # the leaves stay in their bag; unknown containers hold nothing here
        if substance == water:
            spec = particle_spec(catalogue, water, WATER_RGBA)
            groups.append(ParticleGroup(water, container, spec))
            doses[water] = spec.count
            continue
        beverage = catalogue.beverage(substance)
        spec = particle_spec(catalogue, substance, beverage.colour)
        package = container_of(catalogue, beverage)
        if package.droppable:
            continue  # the package itself is the serving (at(bag, cup))
        if not (package.tippable or package.scoopable):
            continue  # its content stays in the package
        stock = package.scoopable
        if stock:
            spec = stock_spec(spec)
        if stock and container == beverage.key:
            count = stock_geometry(holder, spec.radius).count
            groups.append(ParticleGroup(substance, container, with_count(spec, count), True))
        elif stock:
            groups.append(ParticleGroup(substance, container, with_count(spec, SPOONFUL)))
        else:
            groups.append(ParticleGroup(substance, container, spec))
    for beverage_key in template.beverages:
        beverage = catalogue.beverage(beverage_key)
        spec = particle_spec(catalogue, beverage.name, beverage.colour)
        stock = container_of(catalogue, beverage).scoopable
        doses.setdefault(beverage.name, SPOONFUL if stock else spec.count)
    doses.setdefault(water, particle_spec(catalogue, water, WATER_RGBA).count)
    return Layout(sim_objects, rgba, masses, groups, doses)


def stock_spec(spec: ParticleSpec) -> ParticleSpec:
    """A stock's particles: :data:`STOCK_RADIUS`, finer than a poured dose's.

    A spoon's bowl holds a few of them.
    """
    return ParticleSpec(spec.count, STOCK_RADIUS, spec.rgba, spec.phase, spec.density)


def with_count(spec: ParticleSpec, count: int) -> ParticleSpec:
    """``spec`` with another particle count."""
    return ParticleSpec(count, spec.radius, spec.rgba, spec.phase, spec.density)


def stock_floors(layout: Layout, owned: Mapping[str, list[ParticleGroup]]) -> dict[str, float]:
    """Height of each stock container's plug top in its own frame, m."""
    floors = {}
    for name, groups in owned.items():
        if any(g.stock for g in groups):
            obj = layout.objects[name]
            stock = stock_geometry(obj, max(g.spec.radius for g in groups))
            floors[name] = stock.plug_center_z + stock.plug_half_height
    return floors


def particle_spec(catalogue: Catalogue, substance: str, rgba: tuple[float, ...]) -> ParticleSpec:
    """The simulated particles of one serving of ``substance`` (see the module docstring)."""
    if substance == catalogue.placeholders.get("water", "water.o"):
        props = catalogue.objects[substance].properties
        radius, count, phase = (
            float(props["particle_radius"]),
            int(props["particles_per_dose"]),
            "liquid",
        )
    else:
        form = catalogue.forms[catalogue.beverage(substance).form]
        radius, count, phase = form.particle_radius, form.particles_per_dose, form.phase
    sim_radius = max(radius, MIN_RADIUS[phase])
    sim_count = max(1, round(count * (radius / sim_radius) ** 3))
    return ParticleSpec(sim_count, sim_radius, tuple(rgba), phase, DENSITY[phase])

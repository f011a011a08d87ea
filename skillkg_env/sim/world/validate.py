"""The catalogue checked before anything is simulated: can every tool and package be built?

:func:`check_catalogue` runs the layout's arithmetic (no MJCF, no compilation) over every
beverage and tool of a catalogue, so that a packaging without a container model, an opening
larger than a body, walls thicker than it, a dose that does not fit its package or the cup, or
a tool's mass of zero is reported with the catalogue entry and field before a world is built.
"""

from __future__ import annotations

from kg.errors import DataFormatError
from kg.makedrink.model import Catalogue
from skillkg_env.sim.world.cavities import Cavity, cavity
from skillkg_env.sim.world.layout import (
    SPOONFUL,
    STOCK_RADIUS,
    WATER_RGBA,
    SimObject,
    container_of,
    particle_spec,
    sim_size,
    stock_geometry,
)
from skillkg_env.sim.world.particles import pack


def check_catalogue(catalogue: Catalogue) -> None:
    """Check, before anything is simulated, that every beverage and tool can be built.

    Each tool (cup, kettle, spoon) needs a positive mass and three positive extents; each
    beverage's packaging a container model its size can be built as; its serving must fit
    it (a stock: two loose layers over a plug) and, with a dose of water, the cup (a prepared
    Stir task starts with both in the cup); the kettle must hold a dose of water.

    Raises:
        DataFormatError: Naming the catalogue entry and the field to fix.
    """
    names = catalogue.placeholders
    tools = {k: names[k] for k in ("cup", "kettle", "spoon") if k in names}
    sizes = {}
    for kind, entity in tools.items():
        entry = f"objects.{entity.split('.')[0]}"
        props = catalogue.objects[entity].properties if entity in catalogue.objects else {}
        mass, size = props.get("mass"), props.get("size")
        if isinstance(mass, bool) or not isinstance(mass, int | float) or mass <= 0:
            raise _error(catalogue, entry, "properties.mass", f"needs a mass > 0 kg, got {mass!r}")
        if (
            not isinstance(size, list | tuple)
            or len(size) != 3
            or any(isinstance(v, bool) or not isinstance(v, int | float) or v <= 0 for v in size)
        ):
            raise _error(
                catalogue, entry, "properties.size", f"needs 3 extents > 0 m, got {size!r}"
            )
        sizes[kind] = tuple(float(v) for v in size)
    water = particle_spec(catalogue, names.get("water", "water.o"), WATER_RGBA)
    for kind in ("cup", "kettle"):
        if kind in sizes:
            _fits(
                catalogue,
                f"objects.{tools[kind].split('.')[0]}",
                "properties.size",
                cavity(kind, sizes[kind]),
                water.count,
                water.radius,
                "a dose of water",
            )
    for beverage in catalogue.beverages.values():
        entry = f"beverages.{beverage.key}"
        container = container_of(catalogue, beverage)
        spec = particle_spec(catalogue, beverage.name, beverage.colour)
        size = sim_size(beverage, container, spec.radius)
        if container.scoopable:
            obj = SimObject(
                beverage.name, beverage.key, container.body, size, None, None, container
            )
            try:
                stock_geometry(obj, STOCK_RADIUS)
            except ValueError as error:
                raise _error(catalogue, entry, "size", str(error)) from None
            serving, radius = SPOONFUL, STOCK_RADIUS
        elif container.tippable:
            _fits(
                catalogue,
                entry,
                "size",
                cavity(container.body, size, container),
                spec.count,
                spec.radius,
                f"its dose ({beverage.form}: particles_per_dose)",
            )
            serving, radius = spec.count, spec.radius
        else:
            continue
        if "cup" in sizes:
            _fits(
                catalogue,
                entry,
                "form",
                cavity("cup", sizes["cup"]),
                serving + water.count,
                max(radius, water.radius),
                f"its serving and a dose of water in the cup ({tools['cup']})",
            )


def _fits(
    catalogue: Catalogue,
    entry: str,
    field: str,
    space: Cavity | None,
    count: int,
    radius: float,
    what: str,
) -> None:
    try:
        if space is None:
            raise ValueError("it has no inside")
        pack(space, count, radius)
    except ValueError as error:
        raise _error(
            catalogue,
            entry,
            field,
            f"{what} ({count} simulated particles of {radius} m) does not fit: {error}",
        ) from None


def _error(catalogue: Catalogue, entry: str, field: str, message: str) -> DataFormatError:
    return DataFormatError(catalogue.path, f"field '{field}': {message}", entry=entry)

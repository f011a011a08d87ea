"""MJCF pieces the world adds to a scene: particles, stock plugs, pin welds.

:func:`skillkg_env.sim.world.scene.build_scene` composes the platform, the robot and the
objects (:func:`object_specs`); the world then fills the containers (:func:`fill`) and
declares the scoop's inactive pin welds (:func:`add_pin_welds`); the world then rewrites the
``home`` keyframe (:func:`skillkg_env.sim.world.scene.add_home_key`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from dm_control import mjcf

from skillkg_env.sim.frames import yaw_rotation
from skillkg_env.sim.naming import particle_name, pin_weld_name
from skillkg_env.sim.world import objects
from skillkg_env.sim.world.cavities import cavity as container_cavity
from skillkg_env.sim.world.layout import (
    DENSITY,
    MIN_EMPTY_MASS_FRACTION,
    Layout,
    ParticleGroup,
    SimObject,
    Stock,
    stock_geometry,
)
from skillkg_env.sim.world.particles import add_particles, pack
from skillkg_env.sim.world.scene import ObjectSpec, Placement, spawn_position
from skillkg_env.sim.world.welds import PIN_SOLREF


def _add_stock_plug(root: mjcf.RootElement, obj: SimObject, stock: Stock, rgba) -> None:
    # The attached model's own worldbody (attachment frames take no geoms).
    body = root.find("geom", f"{obj.name}/bottom").root.worldbody
    mass = DENSITY["powder"] * math.pi * stock.radius**2 * 2 * stock.plug_half_height
    body.add(
        "geom",
        name="stock",
        type="cylinder",
        size=[stock.radius, stock.plug_half_height],
        pos=[0.0, 0.0, stock.plug_center_z],
        mass=mass,
        rgba=list(rgba),
        contype=1,
        conaffinity=1,
        friction=objects.OBJECT_FRICTION,
    )


def object_specs(
    layout: Layout,
    placements: Mapping[str, Placement],
    owned: Mapping[str, list[ParticleGroup]],
) -> list[ObjectSpec]:
    """The scene's object specs, each object at its area.

    An object that starts inside another is built beside it (and dropped in later); an
    object's mass is the catalogue's less its particles'.
    """
    specs = []
    for name, obj in layout.objects.items():
        content = sum(g.spec.mass * g.spec.count for g in owned.get(name, []))
        full = layout.masses[name]
        mass = max(full - content, MIN_EMPTY_MASS_FRACTION * full)
        offset, yaw = placements[name]
        area = obj.area
        if area is None:  # inside its host: built at the host's area, dropped in later
            host = layout.objects[obj.host] if obj.host else None
            area = host.area if host is not None and host.area else "production_area"
            offset = (offset[0] + 0.1, offset[1] + 0.1)
        specs.append(
            ObjectSpec(
                name,
                obj.kind,
                obj.size,
                mass,
                layout.rgba[name],
                area,
                None,
                offset,
                yaw,
                obj.container,
            )
        )
    return specs


def fill(
    root: mjcf.RootElement,
    obj: SimObject,
    groups: list[ParticleGroup],
    placement: Placement,
    rgba: tuple[float, ...],
) -> None:
    """Add a container's particles (and, for a stock, its plug) to the scene."""
    if obj.area is None:
        raise ValueError(f"{obj.name} starts inside another object and cannot hold particles")
    offset, yaw = placement
    base = spawn_position(obj.area, offset)
    stock = None
    if any(g.stock for g in groups):
        stock = stock_geometry(obj, max(g.spec.radius for g in groups))
        _add_stock_plug(root, obj, stock, groups[0].spec.rgba)
    cavity = (
        stock.loose if stock is not None else container_cavity(obj.kind, obj.size, obj.container)
    )
    radius = max(g.spec.radius for g in groups)
    centres = pack(cavity, sum(g.spec.count for g in groups), radius)
    centres = centres @ yaw_rotation(yaw).T + base
    start = 0
    for group in groups:
        add_particles(root, group.prefix, group.spec, centres[start : start + group.spec.count])
        start += group.spec.count


def add_pin_welds(root: mjcf.RootElement, layout: Layout) -> None:
    """Inactive welds spoon -> each stock particle: the scoop abstraction's pins."""
    spoons = [n for n, o in layout.objects.items() if o.kind == "spoon"]
    if not spoons:
        return
    spoon = root.find("attachment_frame", spoons[0])
    for group in layout.groups:
        if not group.stock:
            continue
        for i in range(group.spec.count):
            body = particle_name(group.prefix, i)
            root.equality.add(
                "weld",
                name=pin_weld_name(spoons[0], body),
                body1=spoon,
                body2=root.find("body", body),
                active=False,
                solref=PIN_SOLREF,
            )

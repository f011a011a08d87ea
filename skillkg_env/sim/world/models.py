"""MJCF pieces the world adds to a scene: particles, stock plugs, pin welds, the tea bag.

:func:`skillkg_env.sim.world.scene.build_scene` composes the platform, the robot and the
objects; the world then fills the containers (:func:`fill`), declares the scoop's inactive pin
welds (:func:`add_pin_welds`), attaches its tea bags (:func:`attach_tea_bag`, a model of this
module: :func:`tea_bag_on_string`); the world then rewrites the ``home`` keyframe
(:func:`skillkg_env.sim.world.scene.add_home_key`).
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
    TEA_BAG_STRING,
    TEA_BAG_TAG,
    Layout,
    ParticleGroup,
    SimObject,
    Stock,
    stock_geometry,
)
from skillkg_env.sim.world.particles import add_particles, pack
from skillkg_env.sim.world.scene import ObjectSpec, Placement, attach_object, spawn_position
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
            ObjectSpec(name, obj.kind, obj.size, mass, layout.rgba[name], area, None, offset, yaw)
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
        stock = stock_geometry(obj.kind, obj.size, max(g.spec.radius for g in groups))
        _add_stock_plug(root, obj, stock, groups[0].spec.rgba)
        _widen_mouth(root, obj)
    cavity = stock.loose if stock is not None else container_cavity(obj.kind, obj.size)
    radius = max(g.spec.radius for g in groups)
    centres = pack(cavity, sum(g.spec.count for g in groups), radius)
    centres = centres @ yaw_rotation(yaw).T + base
    start = 0
    for group in groups:
        add_particles(root, group.prefix, group.spec, centres[start : start + group.spec.count])
        start += group.spec.count


def _widen_mouth(root: mjcf.RootElement, obj: SimObject) -> None:
    """Remove a stock jar's neck: the catalogue's jar is wide-mouthed, a spoon must get in."""
    for geom in root.find_all("geom"):
        if geom.full_identifier.startswith(f"{obj.name}/neck_"):
            geom.remove()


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


def attach_tea_bag(root: mjcf.RootElement, spec: ObjectSpec) -> None:
    """Attach a :func:`tea_bag_on_string` as the scene attaches its objects."""
    model = tea_bag_on_string(spec.name, spec.size, spec.mass, spec.rgba)
    attach_object(root, model, spec.name, spawn_position(spec.area, spec.offset), spec.yaw)


def tea_bag_on_string(
    name: str, size: tuple[float, float, float], mass: float, rgba: tuple[float, ...]
) -> mjcf.RootElement:
    """A tea bag lying flat whose stiff string stands up from the pouch to a paper tag.

    The simulation's tea bag (see the module docstring): a real bag is lifted, dipped and
    hung over the rim by its string; a rigid string that stands straight up lets a top-down
    gripper hold the tag above a cup's rim while the pouch is inside. The tag is a vertical
    plate thin along y (the fingers close along y); ``grasp`` is its centre.
    """
    lx, ly, lz = size
    tx, ty, tz = TEA_BAG_TAG
    root = mjcf.RootElement(model=name)
    root.asset.add("material", name="material", rgba=list(rgba))
    root.asset.add("material", name="tag_material", rgba=[0.95, 0.95, 0.9, 1.0])
    root.default.geom.set_attributes(
        contype=1,
        conaffinity=1,
        condim=3,
        friction=objects.OBJECT_FRICTION,
        solref=objects.OBJECT_SOLREF,
        material="material",
    )
    volumes = {
        "pouch": lx * ly * lz,
        "string": math.pi * 0.001**2 * TEA_BAG_STRING,
        "tag": tx * ty * tz,
    }
    total = sum(volumes.values())
    body = root.worldbody
    body.add(
        "geom",
        name="pouch",
        type="box",
        size=[lx / 2, ly / 2, lz / 2],
        pos=[0, 0, lz / 2],
        mass=mass * volumes["pouch"] / total,
    )
    top = lz + TEA_BAG_STRING
    body.add(
        "geom",
        name="string",
        type="capsule",
        size=[0.001],
        fromto=[0, 0, lz, 0, 0, top],
        mass=mass * volumes["string"] / total,
    )
    body.add(
        "geom",
        name="tag",
        type="box",
        size=[tx / 2, ty / 2, tz / 2],
        pos=[0, 0, top + tz / 2],
        mass=mass * volumes["tag"] / total,
        material="tag_material",
    )
    body.add("site", name="grasp", pos=[0, 0, top + tz / 2], size=[0.004], group=4)
    body.add("site", name="pouch", pos=[0, 0, lz / 2], size=[0.004], group=4)
    return root

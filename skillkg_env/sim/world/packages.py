"""Packages built from their catalogue container model: vessels and bags.

A catalogue packaging says how its packages are built (:class:`kg.makedrink.containers.Container`:
body, wall, opening size and position, neck, rim); :func:`package` turns one beverage's package
(its size, mass and colour) into an MJCF model, so a new packaging needs a table in the
catalogue and no code:

* ``cylinder``: a bottom disc and a ring of wall boxes; with ``neck < 1`` the body narrows at
  that share of the height into a flat shoulder and a neck ring as wide (inside) as the
  opening; else an ``opening < 1`` leaves a round hole of the opening's width in a flat top; a
  ``rim`` adds a rolled ring outside the top.
* ``box``: a bottom and four walls; an ``opening < 1`` is a slot across the inside depth (y)
  spanning the opening's width along x, at the centre or against the +x wall, the rest of the
  top covered by panels.
* ``bag``: a tea bag lying flat (:func:`bag`): a pouch whose stiff string stands up to a paper
  tag (a real bag is lifted, dipped and hung over the rim by its string; a rigid string that
  stands straight up lets a top-down gripper hold the tag above a cup's rim while the pouch is
  inside). The pouch is porous (:mod:`skillkg_env.sim.world.build`).

Every vessel carries the sites ``grasp``, ``mouth`` (the middle of the opening at the top; of
an edge slot: of its span up to the outer edge) and ``cavity``; a bag ``grasp`` (its tag) and
``pouch``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from dm_control import mjcf

from kg.makedrink.containers import Container
from skillkg_env.sim.world.objects import (
    BOTTOM,
    LIFT,
    Builder,
    extents,
    object_root,
    open_vessel,
)

RIM_HEIGHT = 0.006  # m, height of a rolled rim
GRASP_HEIGHT = 0.55  # of the body's height, its grasp site (a necked body: 0.4)
NECKED_GRASP_HEIGHT = 0.4
TEA_BAG_SIZE = (0.04, 0.04, 0.01)  # m, a tea bag lying flat: pouch x, y, thickness
TEA_BAG_STRING = 0.075  # m, the (stiff) string rising from the pouch's centre to its tag
TEA_BAG_TAG = (0.02, 0.002, 0.024)  # m, the paper tag on top of the string: x, y, z extents
STRING_RADIUS = 0.001  # m
TAG_RGBA = (0.95, 0.95, 0.9, 1.0)


def package(
    name: str,
    size: Sequence[float],
    mass: float,
    rgba: Sequence[float],
    container: Container,
) -> mjcf.RootElement:
    """The model of one package built as ``container`` (see the module docstring).

    Raises:
        ValueError: If the size cannot be built so (walls thicker than the body, an opening
            larger than it), naming the object.
    """
    if container.body == "bag":
        return bag(name, extents(name, size), mass, rgba)
    if container.body == "cylinder":
        return _cylinder(name, size, mass, rgba, container)
    return _box(name, size, mass, rgba, container)


def opening_width(container: Container, size: Sequence[float]) -> float:
    """The width of a package's opening (its neck's inside), m; 0 for a closed one."""
    return container.opening_width(float(size[0]) - 2 * container.wall)


def shoulder_height(container: Container, height: float) -> float:
    """Where a necked body's shoulder is (its cavity's top plus a wall), m; else the top."""
    return container.neck * height if container.neck < 1 else height


def _checked(name: str, size: Sequence[float], container: Container) -> tuple[float, ...]:
    x, y, z = extents(name, size)
    if container.body == "cylinder" and abs(x - y) > 1e-3:
        raise ValueError(f"{name}: a cylinder needs x = y (its diameter), got {x} and {y} m")
    if min(x, y) <= 2 * container.wall:
        raise ValueError(f"{name}: {min(x, y)} m is too small for {container.wall} m walls")
    inside = x - 2 * container.wall
    if opening_width(container, size) > inside + 1e-9:
        raise ValueError(f"{name}: its opening is larger than its body's inside ({inside} m)")
    return x, y, z


def _cylinder(name, size, mass, rgba, container: Container) -> mjcf.RootElement:
    x, _, height = _checked(name, size, container)
    radius, wall = x / 2, container.wall
    b = Builder(name, mass, rgba)
    hole = opening_width(container, size) / 2
    if container.neck < 1:
        shoulder = shoulder_height(container, height)
        b.cylinder("bottom", radius, BOTTOM / 2, [0, 0, BOTTOM / 2])
        b.ring("wall", radius - wall, LIFT, shoulder, thickness=wall)
        b.annulus("shoulder", hole + wall / 2, radius - wall / 2, shoulder - wall / 2, wall)
        b.ring("neck", hole, shoulder - wall, height, thickness=wall)
        b.site("grasp", [0, 0, NECKED_GRASP_HEIGHT * height])
        b.site("mouth", [0, 0, height])
        b.site("cavity", [0, 0, (BOTTOM + shoulder) / 2])
    else:
        open_vessel(b, radius, height, wall)
        if container.opening < 1:
            b.annulus("top", hole, radius - wall / 2, height - wall / 2, wall)
    if container.rim > 0:
        b.ring("rim", radius, height - RIM_HEIGHT, height, thickness=container.rim)
    return b.finish()


def _box(name, size, mass, rgba, container: Container) -> mjcf.RootElement:
    lx, ly, lz = _checked(name, size, container)
    wall = container.wall
    b = Builder(name, mass, rgba)
    b.box("bottom", [lx / 2, ly / 2, BOTTOM / 2], [0, 0, BOTTOM / 2])
    hz, z = (lz - LIFT) / 2, (lz + LIFT) / 2
    for side, half, pos in (
        ("wall_px", [wall / 2, ly / 2, hz], [lx / 2 - wall / 2, 0, z]),
        ("wall_nx", [wall / 2, ly / 2, hz], [-lx / 2 + wall / 2, 0, z]),
        ("wall_py", [lx / 2 - wall, wall / 2, hz], [0, ly / 2 - wall / 2, z]),
        ("wall_ny", [lx / 2 - wall, wall / 2, hz], [0, -ly / 2 + wall / 2, z]),
    ):
        b.box(side, half, pos)
    b.site("grasp", [0, 0, GRASP_HEIGHT * lz])
    b.site("cavity", [0, 0, (BOTTOM + lz) / 2])
    mouth_x = 0.0
    if container.opening < 1:
        width = opening_width(container, size)
        inner = lx / 2 - wall  # m, the inside face of the +x wall
        if container.opening_at == "edge":
            spans = [(-lx / 2, inner - width)]
            mouth_x = (inner - width + lx / 2) / 2
        else:
            spans = [(-lx / 2, -width / 2), (width / 2, lx / 2)]
        for i, (x0, x1) in enumerate(spans):
            if x1 > x0:
                half = [(x1 - x0) / 2, ly / 2, wall / 2]
                b.box(f"top_{i}", half, [(x0 + x1) / 2, 0, lz - wall / 2])
    b.site("mouth", [mouth_x, 0, lz])
    return b.finish()


def bag(
    name: str, size: tuple[float, float, float], mass: float, rgba: Sequence[float]
) -> mjcf.RootElement:
    """A tea bag lying flat whose stiff string stands up from the pouch to a paper tag.

    The tag is a vertical plate thin along y (the fingers close along y); ``grasp`` is its
    centre, ``pouch`` the pouch's.
    """
    lx, ly, lz = size
    tx, ty, tz = TEA_BAG_TAG
    root = object_root(name, mass, rgba)
    root.asset.add("material", name="tag_material", rgba=list(TAG_RGBA))
    volumes = {
        "pouch": lx * ly * lz,
        "string": math.pi * STRING_RADIUS**2 * TEA_BAG_STRING,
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
        size=[STRING_RADIUS],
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

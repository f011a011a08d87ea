"""The fillable volumes of the containers, and which points lie in them.

:func:`cavity` gives the volume a tool (:mod:`~skillkg_env.sim.world.objects`) or a package
(:mod:`~skillkg_env.sim.world.packages`) can be filled in (object frame); :func:`in_cavity`
tells which world points lie inside a container's volume.
Particles are packed into cavities (:mod:`~skillkg_env.sim.world.particles`) and counted in
them (:mod:`~skillkg_env.sim.world.queries`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from kg.makedrink.containers import Container
from skillkg_env.sim.world import objects
from skillkg_env.sim.world.objects import (
    BOTTOM,
    SPOON_FLOOR,
    WALL,
    extents,
    radius_height,
    spoon_bowl,
)


@dataclass(frozen=True)
class Cavity:
    """Fillable volume of a container in its object frame.

    Attributes:
        center: Centre of the volume, m.
        half_extents: (radius, radius, half height) for a cylinder, half sizes for a box, m.
        shape: ``"cylinder"`` or ``"box"``.
    """

    center: tuple[float, float, float]
    half_extents: tuple[float, float, float]
    shape: str

    def heaped(self, height: float) -> Cavity:
        """This volume extended ``height`` m above its top (what is heaped in the opening)."""
        (cx, cy, cz), (hx, hy, hz) = self.center, self.half_extents
        return Cavity((cx, cy, cz + height / 2), (hx, hy, hz + height / 2), self.shape)


def cavity(kind: str, size: Sequence[float], container: Container | None = None) -> Cavity | None:
    """The fillable volume of a tool (``FACTORIES[kind]``) or a package built as ``container``.

    Args:
        kind: A tool's kind, or a package's body (``cylinder``, ``box``, ``bag``).
        size: The object's extents, m.
        container: A package's container model (``None`` for a tool).

    Returns:
        The cavity in the object frame, or None for a bag (solid to the particles it holds).
    """
    if container is not None:
        return _package_cavity(size, container)
    if kind not in objects.FACTORIES:
        raise ValueError(f"unknown object kind {kind!r}; choose one of {sorted(objects.FACTORIES)}")
    if kind == "spoon":
        _, width, thickness = extents(kind, size)
        hx, hy = spoon_bowl(width)
        half = (hx - SPOON_FLOOR, hy - SPOON_FLOOR, (thickness - SPOON_FLOOR) / 2)
        return Cavity((0.0, 0.0, (SPOON_FLOOR + thickness) / 2), half, "box")
    radius, height = radius_height(kind, size)
    top = 0.55 * height if kind == "kettle" else height - WALL
    r_in = radius - WALL
    return Cavity((0.0, 0.0, (BOTTOM + top) / 2), (r_in, r_in, (top - BOTTOM) / 2), "cylinder")


def _package_cavity(size: Sequence[float], container: Container) -> Cavity | None:
    """A package's inside: up to its shoulder (a necked body), else to under its top."""
    if container.body == "bag":
        return None
    lx, ly, lz = extents(container.body, size)
    wall = container.wall
    if container.body == "box":
        top = lz - wall if container.opening < 1 else lz
        half = ((lx - 2 * wall) / 2, (ly - 2 * wall) / 2, (top - BOTTOM) / 2)
        return Cavity((0.0, 0.0, (BOTTOM + top) / 2), half, "box")
    top = (container.neck * lz if container.neck < 1 else lz) - wall
    r_in = lx / 2 - wall
    return Cavity((0.0, 0.0, (BOTTOM + top) / 2), (r_in, r_in, (top - BOTTOM) / 2), "cylinder")


def in_cavity(
    points: np.ndarray,
    body_pos: np.ndarray,
    body_mat: np.ndarray,
    cavity: Cavity,
    slack: float = 0.002,
) -> np.ndarray:
    """Which points lie inside a container's cavity.

    Args:
        points: World positions, shape (n, 3), m.
        body_pos: World position of the container's body, shape (3,), m.
        body_mat: World rotation of the container's body, shape (3, 3) or (9,).
        cavity: The container's cavity (object frame), see :func:`cavity`.
        slack: Tolerance added to every extent, m.

    Returns:
        Boolean mask, shape (n,).
    """
    rotation = np.asarray(body_mat).reshape(3, 3)
    local = (np.asarray(points).reshape(-1, 3) - body_pos) @ rotation
    offset = local - np.asarray(cavity.center)
    half = np.asarray(cavity.half_extents) + slack
    vertical = np.abs(offset[:, 2]) <= half[2]
    if cavity.shape == "cylinder":
        return vertical & (np.hypot(offset[:, 0], offset[:, 1]) <= half[0])
    return vertical & (np.abs(offset[:, 0]) <= half[0]) & (np.abs(offset[:, 1]) <= half[1])

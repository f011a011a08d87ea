"""Factory of the tools' models (cup, kettle, spoon) and the builder shared with packages.

Each factory takes the object's name, size (m), mass (kg) and colour and returns an
:class:`dm_control.mjcf.RootElement` whose geoms sit directly in its worldbody, ready to be
attached to a scene (a free joint is added by the scene). Hollow objects are rings of box
walls plus a bottom, so particles can sit inside and leave through the opening. The object
frame has its origin at the centre of the base, z up. Packages (a beverage's jar, can,
sachet, tea bag, ...) are built from their catalogue container model by
:mod:`skillkg_env.sim.world.packages` with the same :class:`Builder`.

Every model carries three sites: ``grasp`` (where the gripper should close; for the kettle the
handle, for the spoon the handle end), ``mouth`` (centre of the opening, z out of it) and
``cavity`` (centre of the fillable volume). The fillable volume itself is
:func:`skillkg_env.sim.world.cavities.cavity`.

Sizes are the object's extents (x, y, z) in m, as the make-drink catalogue gives them; for
round objects x = y is the body's diameter (a kettle's spout and handle stick out of it):

============  =========================================  ==================================
kind          size (x, y, z)                             opening
============  =========================================  ==================================
cup           (diameter, diameter, height)               open top
kettle        (diameter, diameter, height)               spout at +x, lid on top
spoon         (length, bowl width, thickness)            shallow bowl at the origin
============  =========================================  ==================================
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from dm_control import mjcf

WALL = 0.005  # m, wall thickness of hollow objects
SPOON_FLOOR = 0.003  # m, thickness of a spoon's bowl floor and rim plates
BOTTOM = 0.005  # m, bottom thickness of hollow objects
RING_SEGMENTS = 12  # wall boxes per ring
LIFT = 0.001  # m, walls start this far above the base so only the bottom touches the table
OBJECT_FRICTION = "0.9 0.02 0.001"  # sliding, torsional, rolling
OBJECT_SOLREF = "0.005 1"  # contact time constant s (2.5 steps), damping ratio: rigid walls
SPOON_BOWL_HALF_LENGTH = 0.65  # of the spoon's width: the bowl is 1.3 times as long as wide
KETTLE_HANDLE_OUT = 0.035  # m, the kettle's handle bar beyond its body radius
KETTLE_HANDLE_HEIGHT = 0.575  # of the kettle's height, the middle of its handle bar


def object_root(name: str, mass: float, rgba: Sequence[float]) -> mjcf.RootElement:
    """An object's MJCF root: its ``material`` of ``rgba`` and the objects' contact defaults.

    Raises:
        ValueError: If ``mass`` (kg) is not positive.
    """
    if mass <= 0:
        raise ValueError(f"object {name!r}: mass must be positive, got {mass} kg")
    root = mjcf.RootElement(model=name)
    root.asset.add("material", name="material", rgba=list(rgba))
    root.default.geom.set_attributes(
        contype=1,
        conaffinity=1,
        condim=3,
        friction=OBJECT_FRICTION,
        solref=OBJECT_SOLREF,
        material="material",
    )
    return root


class Builder:
    """Collects geoms and sites of one object and spreads its mass by volume."""

    def __init__(self, name: str, mass: float, rgba: Sequence[float]) -> None:
        self.root = object_root(name, mass, rgba)
        self.mass = mass
        self._geoms: list[tuple[mjcf.Element, float]] = []

    def box(self, name: str, half: Sequence[float], pos: Sequence[float], **kw) -> None:
        """A box geom of half sizes ``half`` at ``pos`` (m)."""
        geom = self.root.worldbody.add("geom", name=name, type="box", size=half, pos=pos, **kw)
        self._geoms.append((geom, 8 * half[0] * half[1] * half[2]))

    def cylinder(self, name: str, radius: float, half_h: float, pos: Sequence[float]) -> None:
        """A vertical cylinder geom (radius and half height, m) at ``pos``."""
        geom = self.root.worldbody.add(
            "geom", name=name, type="cylinder", size=[radius, half_h], pos=pos
        )
        self._geoms.append((geom, math.pi * radius**2 * 2 * half_h))

    def capsule(self, name: str, radius: float, fromto: Sequence[float]) -> None:
        """A capsule geom of ``radius`` between two points (m)."""
        geom = self.root.worldbody.add(
            "geom", name=name, type="capsule", size=[radius], fromto=fromto
        )
        length = math.dist(fromto[:3], fromto[3:])
        self._geoms.append((geom, math.pi * radius**2 * length + 4 / 3 * math.pi * radius**3))

    def site(self, name: str, pos: Sequence[float], **kw) -> None:
        """A site (group 4, hidden by default) at ``pos``."""
        self.root.worldbody.add("site", name=name, pos=pos, size=[0.006], group=4, **kw)

    def ring(
        self,
        prefix: str,
        r_in: float,
        z0: float,
        z1: float,
        *,
        open_segments: Callable[[int], float] | None = None,
        thickness: float = WALL,
    ) -> None:
        """A ring of wall boxes from height z0 to z1 around a circle of inner radius r_in.

        Args:
            prefix: Geom name prefix.
            r_in: Inner radius, m.
            z0: Bottom of the wall, m.
            z1: Top of the wall, m.
            open_segments: Maps a segment index to the height (m) its wall stops at, to cut
                an opening (a spout); None keeps every wall full height.
            thickness: Wall thickness, m.
        """
        r_mid = r_in + thickness / 2
        half_w = (r_in + thickness) * math.tan(math.pi / RING_SEGMENTS)
        for k in range(RING_SEGMENTS):
            top = z1 if open_segments is None else min(z1, open_segments(k))
            if top <= z0:
                continue
            angle = 2 * math.pi * k / RING_SEGMENTS
            quat = [math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)]
            pos = [r_mid * math.cos(angle), r_mid * math.sin(angle), (z0 + top) / 2]
            self.box(f"{prefix}_{k:02d}", [thickness / 2, half_w, (top - z0) / 2], pos, quat=quat)

    def annulus(
        self, prefix: str, r_hole: float, r_out: float, z: float, thickness: float = WALL
    ) -> None:
        """A flat ring (lip or shoulder) of radial boxes between r_hole and r_out at height z."""
        half_w = r_out * math.tan(math.pi / RING_SEGMENTS)
        half_r = (r_out - r_hole) / 2
        for k in range(RING_SEGMENTS):
            angle = 2 * math.pi * k / RING_SEGMENTS
            quat = [math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)]
            r_mid = r_hole + half_r
            pos = [r_mid * math.cos(angle), r_mid * math.sin(angle), z]
            self.box(f"{prefix}_{k:02d}", [half_r, half_w, thickness / 2], pos, quat=quat)

    def finish(self) -> mjcf.RootElement:
        """The model, its mass spread over the geoms by volume."""
        total = sum(volume for _, volume in self._geoms)
        for geom, volume in self._geoms:
            geom.mass = self.mass * volume / total
        return self.root


def extents(kind: str, size: Sequence[float]) -> tuple[float, float, float]:
    """The extents (x, y, z) of an object of ``kind``, m, checked to be three positive ones."""
    if len(size) != 3 or any(s <= 0 for s in size):
        raise ValueError(f"{kind}: size needs 3 positive extents (x, y, z) in m, got {tuple(size)}")
    x, y, z = (float(s) for s in size)
    return x, y, z


def radius_height(kind: str, size: Sequence[float]) -> tuple[float, float]:
    """(outer radius, height) of a round object sized (diameter, diameter, height), m."""
    x, y, z = extents(kind, size)
    if abs(x - y) > 1e-3:
        raise ValueError(f"{kind}: a round object needs x = y (its diameter), got {x} and {y} m")
    if x / 2 <= 2 * WALL:
        raise ValueError(f"{kind}: diameter {x} m is too small for {WALL} m walls")
    return x / 2, z


def open_vessel(b: Builder, radius: float, height: float, wall: float = WALL) -> None:
    """A bottom disc and a ring of walls of ``wall`` m, with the three sites."""
    b.cylinder("bottom", radius, BOTTOM / 2, [0, 0, BOTTOM / 2])
    b.ring("wall", radius - wall, LIFT, height, thickness=wall)
    b.site("grasp", [0, 0, 0.55 * height])
    b.site("mouth", [0, 0, height])
    b.site("cavity", [0, 0, (BOTTOM + height) / 2])


def cup(name: str, size: Sequence[float], mass: float, rgba: Sequence[float]) -> mjcf.RootElement:
    """An open cylindrical cup: a bottom disc and a ring of walls."""
    radius, height = radius_height("cup", size)
    b = Builder(name, mass, rgba)
    open_vessel(b, radius, height)
    return b.finish()


def kettle(
    name: str, size: Sequence[float], mass: float, rgba: Sequence[float]
) -> mjcf.RootElement:
    """A kettle: lidded cylinder, a spout trough at +x and a vertical handle at -x."""
    radius, height = radius_height("kettle", size)
    spout_z = 0.55 * height  # m, bottom of the spout opening
    b = Builder(name, mass, rgba)
    b.cylinder("bottom", radius, BOTTOM / 2, [0, 0, BOTTOM / 2])
    b.ring(
        "wall", radius - WALL, LIFT, height, open_segments=lambda k: spout_z if k == 0 else math.inf
    )
    b.cylinder("lid", radius, WALL / 2, [0, 0, height + WALL / 2])
    # Spout: a trough rising 30 degrees outward from the bottom of the opening.
    tilt = math.radians(30)
    length = 0.06  # m
    half_width = radius * math.tan(math.pi / RING_SEGMENTS)
    quat = [math.cos(-tilt / 2), 0.0, math.sin(-tilt / 2), 0.0]
    cx = radius + length / 2 * math.cos(tilt) - WALL
    cz = spout_z + length / 2 * math.sin(tilt)
    b.box("spout_floor", [length / 2, half_width, WALL / 2], [cx, 0, cz], quat=quat)
    for side, sign in (("left", 1), ("right", -1)):
        pos = [cx, sign * (half_width + WALL / 2), cz + 0.012]
        b.box(f"spout_{side}", [length / 2, WALL / 2, 0.015], pos, quat=quat)
    # Handle: a vertical bar held by two arms.
    bar_x = -(radius + KETTLE_HANDLE_OUT)
    for arm, z in (("handle_low", 0.3 * height), ("handle_high", 0.85 * height)):
        b.box(arm, [0.0185, 0.008, 0.008], [-(radius + 0.0175), 0, z])
    b.capsule("handle_bar", 0.011, [bar_x, 0, 0.3 * height, bar_x, 0, 0.85 * height])
    b.site("grasp", [bar_x, 0, KETTLE_HANDLE_HEIGHT * height])
    tip = [radius - WALL + length * math.cos(tilt), 0, spout_z + length * math.sin(tilt)]
    b.site("mouth", tip)
    b.site("cavity", [0, 0, (BOTTOM + spout_z) / 2])
    return b.finish()


def spoon(name: str, size: Sequence[float], mass: float, rgba: Sequence[float]) -> mjcf.RootElement:
    """A stirring spoon lying flat: a shallow box bowl at the origin and a handle along +x.

    The bowl is as wide as the spoon and 1.3 times as long; its rim is as high as the handle
    is thick.
    """
    length, width, thickness = extents("spoon", size)
    hx, hy = spoon_bowl(width)
    handle_len = length - 2 * hx
    if handle_len <= 0 or thickness <= SPOON_FLOOR + LIFT:
        raise ValueError(f"spoon: size {tuple(size)} m leaves no handle or no bowl depth")
    b = Builder(name, mass, rgba)
    b.box("bowl_floor", [hx, hy, SPOON_FLOOR / 2], [0, 0, SPOON_FLOOR / 2])
    rim_half, rim_z = (thickness - LIFT) / 2, (thickness + LIFT) / 2
    t = SPOON_FLOOR / 2  # half thickness of the rim plates
    for side, pos, half in (
        ("bowl_rim_left", [0, hy - t, rim_z], [hx, t, rim_half]),
        ("bowl_rim_right", [0, -hy + t, rim_z], [hx, t, rim_half]),
        ("bowl_rim_tip", [-hx + t, 0, rim_z], [t, hy - 2 * t, rim_half]),
        ("bowl_rim_heel", [hx - t, 0, rim_z], [t, hy - 2 * t, rim_half]),
    ):
        b.box(side, half, pos)
    half_t = thickness / 2
    b.box("handle", [handle_len / 2, 0.006, half_t], [hx + handle_len / 2, 0, half_t])
    b.site("grasp", [hx + 0.8 * handle_len, 0, half_t])
    b.site("mouth", [0, 0, thickness])
    b.site("cavity", [0, 0, (SPOON_FLOOR + thickness) / 2])
    return b.finish()


def spoon_bowl(width: float) -> tuple[float, float]:
    """Half length and half width of the bowl of a spoon ``width`` m wide, m."""
    return SPOON_BOWL_HALF_LENGTH * width, width / 2


#: The tools' model factories, by kind (packages are built by
#: :func:`skillkg_env.sim.world.packages.package` from their container model).
FACTORIES: dict[str, Callable[..., mjcf.RootElement]] = {
    "cup": cup,
    "kettle": kettle,
    "spoon": spoon,
}
TOOLS = tuple(FACTORIES)

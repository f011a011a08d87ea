"""Factory of container, tool and packaging models built from primitive geoms.

Each public function takes the object's name, size (m), mass (kg) and colour and returns an
:class:`dm_control.mjcf.RootElement` whose geoms sit directly in its worldbody, ready to be
attached to a scene (a free joint is added by the scene). Hollow objects are rings of box
walls plus a bottom, so particles can sit inside and leave through the opening. The object
frame has its origin at the centre of the base, z up.

Every model carries three sites: ``grasp`` (where the gripper should close; for the kettle the
handle, for the spoon the handle end), ``mouth`` (centre of the opening, z out of it; absent
on the tea bag) and ``cavity`` (centre of the fillable volume, absent on the tea bag). The
fillable volume itself is :func:`skillkg_env.sim.world.cavities.cavity`.

Sizes are the object's extents (x, y, z) in m, as the make-drink catalogue gives them; for
round objects x = y is the body's diameter (a kettle's spout and handle stick out of it):

============  =========================================  ==================================
kind          size (x, y, z)                             opening
============  =========================================  ==================================
cup           (diameter, diameter, height)               open top
kettle        (diameter, diameter, height)               spout at +x, lid on top
spoon         (length, bowl width, thickness)            shallow bowl at the origin
jar           (diameter, diameter, height)               neck, radius 0.75 of the inside
tin           (diameter, diameter, height)               open top, rolled rim
can           (diameter, diameter, height)               top opening, radius 0.55
bottle        (diameter, diameter, height)               neck from 70 % of the height
carton        (length, width, height)                    top open over its +x 40 %
sachet        (width, thickness, height)                 open top (torn), 1.5 mm walls
tea_bag       (x, y, z)                                  solid pouch, string and tag
============  =========================================  ==================================
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from dm_control import mjcf

WALL = 0.005  # m, wall thickness of hollow objects
SACHET_WALL = 0.0015  # m, wall thickness of sachets (foil)
SPOON_FLOOR = 0.003  # m, thickness of a spoon's bowl floor and rim plates
BOTTOM = 0.005  # m, bottom thickness of hollow objects
RING_SEGMENTS = 12  # wall boxes per ring
LIFT = 0.001  # m, walls start this far above the base so only the bottom touches the table
OBJECT_FRICTION = "0.9 0.02 0.001"  # sliding, torsional, rolling
OBJECT_SOLREF = "0.005 1"  # contact time constant s (2.5 steps), damping ratio: rigid walls
SPOON_BOWL_HALF_LENGTH = 0.65  # of the spoon's width: the bowl is 1.3 times as long as wide
KETTLE_HANDLE_OUT = 0.035  # m, the kettle's handle bar beyond its body radius
KETTLE_HANDLE_HEIGHT = 0.575  # of the kettle's height, the middle of its handle bar
JAR_NECK = 0.75  # of a jar's inside radius, the radius of its neck's opening
CAN_OPENING = 0.55  # of a can's inside radius, the radius of its top's opening


class _Builder:
    """Collects geoms and sites of one object and spreads its mass by volume."""

    def __init__(self, name: str, mass: float, rgba: Sequence[float]) -> None:
        if mass <= 0:
            raise ValueError(f"object {name!r}: mass must be positive, got {mass} kg")
        self.root = mjcf.RootElement(model=name)
        self.root.asset.add("material", name="material", rgba=list(rgba))
        self.root.default.geom.set_attributes(
            contype=1,
            conaffinity=1,
            condim=3,
            friction=OBJECT_FRICTION,
            solref=OBJECT_SOLREF,
            material="material",
        )
        self.mass = mass
        self._geoms: list[tuple[mjcf.Element, float]] = []

    def box(self, name: str, half: Sequence[float], pos: Sequence[float], **kw) -> None:
        geom = self.root.worldbody.add("geom", name=name, type="box", size=half, pos=pos, **kw)
        self._geoms.append((geom, 8 * half[0] * half[1] * half[2]))

    def cylinder(self, name: str, radius: float, half_h: float, pos: Sequence[float]) -> None:
        geom = self.root.worldbody.add(
            "geom", name=name, type="cylinder", size=[radius, half_h], pos=pos
        )
        self._geoms.append((geom, math.pi * radius**2 * 2 * half_h))

    def capsule(self, name: str, radius: float, fromto: Sequence[float]) -> None:
        geom = self.root.worldbody.add(
            "geom", name=name, type="capsule", size=[radius], fromto=fromto
        )
        length = math.dist(fromto[:3], fromto[3:])
        self._geoms.append((geom, math.pi * radius**2 * length + 4 / 3 * math.pi * radius**3))

    def site(self, name: str, pos: Sequence[float], **kw) -> None:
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

    def annulus(self, prefix: str, r_hole: float, r_out: float, z: float) -> None:
        """A flat ring (lip or shoulder) of radial boxes between r_hole and r_out at height z."""
        half_w = r_out * math.tan(math.pi / RING_SEGMENTS)
        half_r = (r_out - r_hole) / 2
        for k in range(RING_SEGMENTS):
            angle = 2 * math.pi * k / RING_SEGMENTS
            quat = [math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)]
            r_mid = r_hole + half_r
            pos = [r_mid * math.cos(angle), r_mid * math.sin(angle), z]
            self.box(f"{prefix}_{k:02d}", [half_r, half_w, WALL / 2], pos, quat=quat)

    def finish(self) -> mjcf.RootElement:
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


def _open_vessel(b: _Builder, radius: float, height: float) -> None:
    b.cylinder("bottom", radius, BOTTOM / 2, [0, 0, BOTTOM / 2])
    b.ring("wall", radius - WALL, LIFT, height)
    b.site("grasp", [0, 0, 0.55 * height])
    b.site("mouth", [0, 0, height])
    b.site("cavity", [0, 0, (BOTTOM + height) / 2])


def cup(name: str, size: Sequence[float], mass: float, rgba: Sequence[float]) -> mjcf.RootElement:
    """An open cylindrical cup: a bottom disc and a ring of walls."""
    radius, height = radius_height("cup", size)
    b = _Builder(name, mass, rgba)
    _open_vessel(b, radius, height)
    return b.finish()


def tin(name: str, size: Sequence[float], mass: float, rgba: Sequence[float]) -> mjcf.RootElement:
    """An opened tin: a wide open cylinder with an outer rim at the top."""
    radius, height = radius_height("tin", size)
    b = _Builder(name, mass, rgba)
    _open_vessel(b, radius, height)
    b.ring("rim", radius, height - 0.006, height, thickness=0.003)
    return b.finish()


def _narrowed(
    kind: str, part: str, opening: float, name: str, size: Sequence[float], mass: float, rgba
) -> mjcf.RootElement:
    """An open cylinder whose top ring ``part`` leaves an opening of ``opening`` x its inside."""
    radius, height = radius_height(kind, size)
    b = _Builder(name, mass, rgba)
    _open_vessel(b, radius, height)
    b.annulus(part, opening * (radius - WALL), radius - WALL / 2, height - WALL / 2)
    return b.finish()


def jar(name: str, size: Sequence[float], mass: float, rgba: Sequence[float]) -> mjcf.RootElement:
    """An opened jar: a cylinder whose neck narrows to 75 % of the inside radius."""
    return _narrowed("jar", "neck", JAR_NECK, name, size, mass, rgba)


def can(name: str, size: Sequence[float], mass: float, rgba: Sequence[float]) -> mjcf.RootElement:
    """An opened drink can: a cylinder with a top whose central opening has radius 0.55."""
    return _narrowed("can", "top", CAN_OPENING, name, size, mass, rgba)


def bottle(
    name: str, size: Sequence[float], mass: float, rgba: Sequence[float]
) -> mjcf.RootElement:
    """A bottle: body up to 70 % of the height, a flat shoulder, and a neck above it."""
    radius, height = radius_height("bottle", size)
    neck_in = max(0.4 * radius, 0.018)  # m, wide enough for two particles side by side
    if neck_in + WALL >= radius:
        raise ValueError(f"bottle: radius {radius} m is too small for a {neck_in} m neck")
    shoulder = 0.7 * height
    b = _Builder(name, mass, rgba)
    b.cylinder("bottom", radius, BOTTOM / 2, [0, 0, BOTTOM / 2])
    b.ring("wall", radius - WALL, LIFT, shoulder)
    b.annulus("shoulder", neck_in + WALL / 2, radius - WALL / 2, shoulder - WALL / 2)
    b.ring("neck", neck_in, shoulder - WALL, height)
    b.site("grasp", [0, 0, 0.4 * height])
    b.site("mouth", [0, 0, height])
    b.site("cavity", [0, 0, (BOTTOM + shoulder) / 2])
    return b.finish()


def kettle(
    name: str, size: Sequence[float], mass: float, rgba: Sequence[float]
) -> mjcf.RootElement:
    """A kettle: lidded cylinder, a spout trough at +x and a vertical handle at -x."""
    radius, height = radius_height("kettle", size)
    spout_z = 0.55 * height  # m, bottom of the spout opening
    b = _Builder(name, mass, rgba)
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
    b = _Builder(name, mass, rgba)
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


def carton(
    name: str, size: Sequence[float], mass: float, rgba: Sequence[float]
) -> mjcf.RootElement:
    """An opened carton: a box with a top panel over its -x 60 %, open over the +x 40 %."""
    lx, ly, lz = extents("carton", size)
    b = _Builder(name, mass, rgba)
    _box_vessel(b, lx, ly, lz)
    panel = 0.6 * lx
    b.box("top", [panel / 2, ly / 2, WALL / 2], [-lx / 2 + panel / 2, 0, lz - WALL / 2])
    b.site("mouth", [lx / 2 - 0.2 * lx, 0, lz])
    return b.finish()


def sachet(
    name: str, size: Sequence[float], mass: float, rgba: Sequence[float]
) -> mjcf.RootElement:
    """A torn-open sachet standing upright: a thin box open at the top."""
    lx, ly, lz = extents("sachet", size)
    if ly <= 2 * SACHET_WALL:
        raise ValueError(f"sachet: thickness {ly} m must exceed two walls ({2 * SACHET_WALL} m)")
    b = _Builder(name, mass, rgba)
    _box_vessel(b, lx, ly, lz, SACHET_WALL)
    b.site("mouth", [0, 0, lz])
    return b.finish()


def tea_bag(
    name: str, size: Sequence[float], mass: float, rgba: Sequence[float]
) -> mjcf.RootElement:
    """A tea bag lying flat: a solid pouch with a string and a paper tag."""
    lx, ly, lz = extents("tea_bag", size)
    b = _Builder(name, mass, rgba)
    b.box("pouch", [lx / 2, ly / 2, lz / 2], [0, 0, lz / 2])
    b.capsule("string", 0.001, [lx / 2, 0, lz / 2, lx / 2 + 0.04, 0, 0.002])
    b.box("tag", [0.01, 0.012, 0.001], [lx / 2 + 0.05, 0, 0.001])
    b.site("grasp", [0, 0, lz / 2])
    return b.finish()


def _box_vessel(b: _Builder, lx: float, ly: float, lz: float, wall: float = WALL) -> None:
    """Bottom and four walls of a box open at the top, with grasp and cavity sites."""
    if min(lx, ly) <= 2 * wall:
        raise ValueError(f"box vessel of {lx} x {ly} m is too small for {wall} m walls")
    b.box("bottom", [lx / 2, ly / 2, BOTTOM / 2], [0, 0, BOTTOM / 2])
    hz, z = (lz - LIFT) / 2, (lz + LIFT) / 2
    for name, half, pos in (
        ("wall_px", [wall / 2, ly / 2, hz], [lx / 2 - wall / 2, 0, z]),
        ("wall_nx", [wall / 2, ly / 2, hz], [-lx / 2 + wall / 2, 0, z]),
        ("wall_py", [lx / 2 - wall, wall / 2, hz], [0, ly / 2 - wall / 2, z]),
        ("wall_ny", [lx / 2 - wall, wall / 2, hz], [0, -ly / 2 + wall / 2, z]),
    ):
        b.box(name, half, pos)
    b.site("grasp", [0, 0, 0.55 * lz])
    b.site("cavity", [0, 0, (BOTTOM + lz) / 2])


FACTORIES: dict[str, Callable[..., mjcf.RootElement]] = {
    "cup": cup,
    "kettle": kettle,
    "spoon": spoon,
    "jar": jar,
    "tin": tin,
    "sachet": sachet,
    "tea_bag": tea_bag,
    "can": can,
    "bottle": bottle,
    "carton": carton,
}
TOOLS = ("cup", "kettle", "spoon")
PACKAGING = ("jar", "tin", "sachet", "tea_bag", "can", "bottle", "carton")

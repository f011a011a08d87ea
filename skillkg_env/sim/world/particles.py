"""Particle sets standing in for liquids and powders.

A particle is a small sphere on its own free body, named ``<owner>_particle_<i>``
(:func:`skillkg_env.sim.naming.particle_name`) so that planning and goal checks can find (and
ignore) them by :data:`~skillkg_env.sim.naming.PARTICLE_TAG`. Two phases:

* ``liquid``: frictionless (``condim`` 1) spheres that flow out of a tipped container;
* ``powder``: spheres with sliding friction (``condim`` 3) that pile up but still pour.

Particles carry ``priority`` 1, so their contact settings win over the container's (MuJoCo
otherwise takes the larger ``condim`` of the pair). The contact time constant is 10 ms, five
time steps of 2 ms, which keeps stacks of light spheres from jittering or exploding.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from dm_control import mjcf

from skillkg_env.sim.naming import particle_name
from skillkg_env.sim.world.cavities import Cavity

PHASES = ("liquid", "powder")
PARTICLE_GAP = 0.0005  # m, clearance between packed particles and from the walls
PARTICLE_SOLREF = "0.01 1"  # time constant s, damping ratio
_PHASE_CONTACT = {
    "liquid": {"condim": 1, "friction": "0.0 0.0 0.0"},
    "powder": {"condim": 3, "friction": "0.4 0.005 0.0001"},
}


@dataclass(frozen=True)
class ParticleSpec:
    """A set of particles that starts inside a container.

    Attributes:
        count: Number of particles.
        radius: Sphere radius, m.
        rgba: Colour.
        phase: ``"liquid"`` or ``"powder"``.
        density: Material density, kg/m^3 (water 1000; ground coffee about 400).
    """

    count: int
    radius: float
    rgba: tuple[float, float, float, float] = (0.35, 0.55, 0.9, 1.0)
    phase: str = "liquid"
    density: float = 1000.0

    def __post_init__(self) -> None:
        if self.count < 1:
            raise ValueError(f"particle count must be at least 1, got {self.count}")
        if not 0.001 <= self.radius <= 0.02:
            raise ValueError(f"particle radius must lie in [0.001, 0.02] m, got {self.radius}")
        if self.phase not in PHASES:
            raise ValueError(f"particle phase must be one of {PHASES}, got {self.phase!r}")
        if self.density <= 0:
            raise ValueError(f"particle density must be positive, got {self.density} kg/m^3")

    @property
    def mass(self) -> float:
        """Mass of one particle, kg."""
        return self.density * 4 / 3 * math.pi * self.radius**3


def pack(cavity: Cavity, count: int, radius: float) -> np.ndarray:
    """Particle centres filling ``cavity`` from its bottom, layer by layer.

    Args:
        cavity: The container's fillable volume (object frame).
        count: Number of particles.
        radius: Particle radius, m.

    Returns:
        Centres in the object frame, shape (count, 3), m.

    Raises:
        ValueError: If the cavity holds fewer than ``count`` particles of this radius.
    """
    spacing = 2 * radius + PARTICLE_GAP
    cx, cy, cz = cavity.center
    hx, hy, hz = cavity.half_extents
    reach_x = hx - radius - PARTICLE_GAP
    reach_y = hy - radius - PARTICLE_GAP
    layer = []
    if reach_x >= 0 and reach_y >= 0:
        nx = int(reach_x // spacing)
        ny = int(reach_y // spacing)
        for i in range(-nx, nx + 1):
            for j in range(-ny, ny + 1):
                x, y = i * spacing, j * spacing
                inside = (
                    math.hypot(x, y) <= reach_x
                    if cavity.shape == "cylinder"
                    else abs(x) <= reach_x and abs(y) <= reach_y
                )
                if inside:
                    layer.append((x, y))
    layer.sort(key=lambda p: (round(math.hypot(*p), 9), p))
    n_layers = int((2 * hz - 2 * PARTICLE_GAP) // spacing)
    capacity = len(layer) * n_layers
    if capacity < count:
        raise ValueError(
            f"a {cavity.shape} cavity of half extents {cavity.half_extents} m holds "
            f"{capacity} particles of radius {radius} m, not {count}; use fewer or smaller "
            "particles or a larger container"
        )
    bottom = cz - hz + PARTICLE_GAP + radius
    centres = [(cx + x, cy + y, bottom + k * spacing) for k in range(n_layers) for x, y in layer]
    return np.asarray(centres[:count])


def add_particles(
    root: mjcf.RootElement, owner: str, spec: ParticleSpec, centres: Sequence[Sequence[float]]
) -> list[str]:
    """Add one free sphere body per centre to the scene's worldbody.

    Args:
        root: The scene root.
        owner: Name of the container that holds them (prefix of the body names).
        spec: Radius, colour, phase and density.
        centres: World positions, shape (n, 3), m.

    Returns:
        The body names, in order.
    """
    material = f"{owner}_particle_material"
    root.asset.add("material", name=material, rgba=list(spec.rgba))
    contact = _PHASE_CONTACT[spec.phase]
    names = []
    for i, centre in enumerate(centres):
        name = particle_name(owner, i)
        body = root.worldbody.add("body", name=name, pos=list(centre))
        body.add("freejoint", name=f"{name}_joint")
        body.add(
            "geom",
            name=f"{name}_geom",
            type="sphere",
            size=[spec.radius],
            mass=spec.mass,
            material=material,
            priority=1,
            solref=PARTICLE_SOLREF,
            contype=1,
            conaffinity=1,
            **contact,
        )
        names.append(name)
    return names

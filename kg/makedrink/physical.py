"""Physically plausible packages: sizes from a packaging's ranges, mass from shape and content.

The mass of a full package (documented in the vocabulary's header too):

    mass = fill * bulk_density(form) * V + density(material) * wall(packaging, material) * A

with V the outer volume and A the surface of the package (m^3, m^2):

* cylinder of diameter d and height h: V = pi d^2 h / 4, A = pi d h + pi d^2 / 2;
* box of width x, depth y and height z: V = x y z, A = 2 (x y + y z + x z).

The physical limits come from the base catalogue, so a catalogue of another robot brings its
own: the gripper's ``stroke`` (the agent the ``{agent}`` placeholder names is ``with`` a
gripper agent that has one), the arm's ``payload`` less the gripper's ``mass``, and the size of
the area the beverage starts on (``{beverage_area}``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from kg.errors import KGError
from kg.makedrink.model import Catalogue

if TYPE_CHECKING:
    from kg.makedrink.vocabulary import PackagingSpec, Vocabulary

SIZE_STEP = 0.001  # m, generated extents are whole millimetres
MASS_STEP = 0.001  # kg, generated masses are whole grams


class LimitError(KGError, ValueError):
    """A base catalogue that does not state a physical limit the generator needs."""


@dataclass(frozen=True)
class Limits:
    """What the robot and the scene allow.

    Attributes:
        stroke: The gripper's largest opening, m.
        payload: What the arm carries beyond its gripper, kg.
        footprint: The largest footprint (x and y) the beverage area takes, m.
    """

    stroke: float
    payload: float
    footprint: float


def _number(catalogue: Catalogue, entity: str, table: str, key: str) -> float:
    section = getattr(catalogue, table)
    if entity not in section or key not in section[entity].properties:
        raise LimitError(
            f"{catalogue.path}: the generator needs {entity}'s property {key!r} ([{table}."
            f"{entity.split('.')[0]}] properties) to keep generated beverages within reach"
        )
    value = section[entity].properties[key]
    if isinstance(value, list):
        return float(min(value))
    return float(value)  # type: ignore[arg-type]


def limits_of(catalogue: Catalogue) -> Limits:
    """The physical limits the base catalogue states (see the module docstring).

    Raises:
        LimitError: If it lacks one of them.
    """
    agent = catalogue.placeholders.get("agent", "")
    area = catalogue.placeholders.get("beverage_area", "")
    grippers = [t for r, t in getattr(catalogue.agents.get(agent), "relations", ()) if r == "with"]
    if not grippers:
        raise LimitError(
            f"{catalogue.path}: the agent {agent or '{agent}'} has no gripper ('with' relation "
            "to an agent with a 'stroke'); the generator needs it"
        )
    gripper = grippers[0]
    payload = _number(catalogue, agent, "agents", "payload")
    payload -= _number(catalogue, gripper, "agents", "mass")
    return Limits(
        stroke=_number(catalogue, gripper, "agents", "stroke"),
        payload=payload,
        footprint=_number(catalogue, area, "scene", "size"),
    )


def extents(spec: PackagingSpec, dims: dict[str, float]) -> tuple[float, float, float]:
    """The (x, y, z) size of a package from its axes (diameter, height or width, depth, height)."""
    if spec.shape == "cylinder":
        return dims["diameter"], dims["diameter"], dims["height"]
    return dims["width"], dims["depth"], dims["height"]


def volume(shape: str, size: tuple[float, float, float]) -> float:
    """Outer volume, m^3."""
    x, y, z = size
    return math.pi * x * x * z / 4 if shape == "cylinder" else x * y * z


def surface(shape: str, size: tuple[float, float, float]) -> float:
    """Outer surface, m^2."""
    x, y, z = size
    if shape == "cylinder":
        return math.pi * x * z + math.pi * x * x / 2
    return 2 * (x * y + y * z + x * z)


def package_mass(
    vocabulary: Vocabulary, packaging: str, form: str, material: str, size: tuple[float, ...]
) -> float:
    """The full package's mass, kg (the formula of the module docstring), unrounded."""
    spec = vocabulary.packagings[packaging]
    size3 = (size[0], size[1], size[2])
    content = spec.fill * vocabulary.forms[form].bulk_density * volume(spec.shape, size3)
    shell = vocabulary.materials[material].density * spec.walls[material]
    return content + shell * surface(spec.shape, size3)


def draw_size(spec: PackagingSpec, rng: np.random.Generator) -> tuple[float, float, float]:
    """A size uniform in the packaging's ranges, in whole millimetres."""
    dims = {}
    for axis, (low, high) in spec.ranges.items():
        steps = round((high - low) / SIZE_STEP)
        dims[axis] = round(low + SIZE_STEP * int(rng.integers(steps + 1)), 3)
    return extents(spec, dims)


def rounded_mass(mass: float) -> float:
    """A mass in whole grams (at least one)."""
    return max(MASS_STEP, round(mass, 3))


def check_packaging(vocabulary: Vocabulary, spec: PackagingSpec, limits: Limits) -> None:
    """Fail if the largest package of ``spec`` would break a limit.

    Raises:
        DataFormatError: Naming the vocabulary entry and field.
    """
    entry = f"packagings.{spec.key}"
    if spec.grip != "none":
        high = spec.ranges[spec.grip][1]
        room = limits.stroke - vocabulary.stroke_margin
        if high > room + 1e-12:
            raise vocabulary.error(
                entry,
                f"the largest {spec.grip} {high} m does not fit the gripper: stroke "
                f"{limits.stroke} m less the margin {vocabulary.stroke_margin} m is {room:.3f} m",
                spec.grip,
            )
    largest = extents(spec, {axis: high for axis, (_, high) in spec.ranges.items()})
    for axis, extent in zip(("x", "y"), largest[:2], strict=True):
        if extent > limits.footprint + 1e-12:
            raise vocabulary.error(
                entry,
                f"its largest {axis} extent {extent} m exceeds the beverage area "
                f"({limits.footprint} m)",
                spec.shape,
            )
    for form in spec.forms:
        for material in spec.walls:
            mass = package_mass(vocabulary, spec.key, form, material, largest)
            if mass > limits.payload:
                raise vocabulary.error(
                    entry,
                    f"the largest {form} package of {material} weighs {mass:.2f} kg, more than "
                    f"the payload {limits.payload:.2f} kg (arm less gripper)",
                    "height",
                )

"""How the simulation builds a packaging and treats a form: the catalogue's physical models.

A packaging's optional ``[packagings.<key>.container]`` table says how its packages are built
from a small set of parametric container models, so that a new packaging (a drink pouch, a
stick pack, a narrow-necked bottle) runs in physics with no code change. A form's optional
``phase`` and ``carbonated`` fields say how its content is simulated. None of these fields
enters the knowledge graph (they describe the simulation, not the knowledge).

Container fields (``[packagings.<key>.container]``; a beverage's ``size`` gives the extents):

=============  ==========================================================================
field          meaning (default)
=============  ==========================================================================
body           ``cylinder`` (x = y is the diameter), ``box`` or ``bag`` (a porous pouch on a
               stiff string, held by its tag; liquid passes through it and it steeps)
wall           wall thickness, m (0.005)
opening        share of the inside width open at the top, 0 (closed) to 1 (open top) (1)
opening_min    the opening's least width, m (0): a narrow neck keeps room for the particles
opening_at     ``centre`` or ``edge`` (against the body's +x side, so it pours toward +x)
neck           share of the height where the body narrows into a neck as wide as the
               opening (1: no neck; the top is flat around the opening)
rim            a rolled rim's thickness outside the body at the top, m (0)
tippable       its content is loose particles that flow out of the opening when it is
               tipped (true; false: the content stays inside, as a bag's leaves do)
scoopable      a stock: it is full, and one serving is one spoonful scooped out (false)
droppable      the package is itself the serving, dropped whole into the cup (false)
pour_back      how far short of the cup's axis its mouth is held while pouring, m, tried in
               order: the stream leaves with some speed (``[0.015, 0.005]``)
=============  ==========================================================================

A box's opening is a slot across its whole inside depth (y) spanning ``opening`` of its inside
length (x), at its centre or against its +x side; a cylinder's is a round hole of the
opening's width in a flat top (or atop its neck).

A packaging without a ``container`` table gets the model of the packaged catalogue's
packaging of the same key (:data:`DEFAULT_CONTAINERS`: jar, tin, sachet, tea_bag, can,
bottle, carton), so that catalogues written before these fields existed keep running; any
other packaging has no model and the simulation says so.

Form fields: ``phase`` (``liquid``: frictionless particles; ``powder``: particles with
friction; default ``liquid`` for the keys ``liquid`` and ``sparkling_liquid``, else
``powder``) and ``carbonated`` (true: stirring it with a spoon foams it over, a declared rule
of the goal checks; default true for the key ``sparkling_liquid``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from kg.makedrink.fields import Entry

BODIES = ("cylinder", "box", "bag")
OPENINGS = ("centre", "edge")
PHASES = ("liquid", "powder")
LIQUID_KEYS = ("liquid", "sparkling_liquid")  # form keys that default to the liquid phase
CARBONATED_KEYS = ("sparkling_liquid",)  # form keys that default to carbonated
FIELDS = (
    "body",
    "wall",
    "opening",
    "opening_min",
    "opening_at",
    "neck",
    "rim",
    "tippable",
    "scoopable",
    "droppable",
    "pour_back",
)
WALL = 0.005  # m, default wall thickness
POUR_BACK = (0.015, 0.005)  # m, default mouth distances short of the cup's axis


@dataclass(frozen=True)
class Container:
    """A packaging's parametric container model (see the module docstring for each field).

    Attributes:
        body: ``cylinder``, ``box`` or ``bag``.
        wall: Wall thickness, m.
        opening: Share of the inside width open at the top (0 closed .. 1 open).
        opening_min: Least width of the opening, m.
        opening_at: ``centre`` or ``edge`` (+x side).
        neck: Share of the height where the neck begins (1: none).
        rim: Rolled rim thickness outside the body, m.
        tippable: Its content is loose and pours when tipped.
        scoopable: A stock a spoonful is scooped from.
        droppable: The whole package is the serving.
        pour_back: Mouth distances short of the cup's axis while pouring, m.
    """

    body: str
    wall: float = WALL
    opening: float = 1.0
    opening_min: float = 0.0
    opening_at: str = "centre"
    neck: float = 1.0
    rim: float = 0.0
    tippable: bool = True
    scoopable: bool = False
    droppable: bool = False
    pour_back: tuple[float, ...] = POUR_BACK

    def opening_width(self, inside: float) -> float:
        """The opening's width in a body whose inside is ``inside`` m wide, m."""
        if self.opening <= 0.0:
            return 0.0
        return max(self.opening * inside, self.opening_min)

    def inside_width(self, size: tuple[float, float, float]) -> float:
        """The inside width along x, across which the opening is measured, m."""
        return size[0] - 2 * self.wall


#: The models of the packaged catalogue's packagings (the defaults of tables left out).
DEFAULT_CONTAINERS: dict[str, Container] = {
    "jar": Container("cylinder", scoopable=True),
    "tin": Container("cylinder", rim=0.003, scoopable=True),
    "sachet": Container("box", wall=0.0015, pour_back=(0.025, 0.015)),
    "tea_bag": Container("bag", tippable=False, droppable=True),
    "can": Container("cylinder", opening=0.55),
    "bottle": Container(
        "cylinder", opening=0.4, opening_min=0.036, neck=0.7, pour_back=(0.02, 0.01)
    ),
    "carton": Container("box", opening=0.3833, opening_at="edge", pour_back=(0.03, 0.02)),
}


def _boolean(e: Entry, field: str, default: bool) -> bool:
    value = e.table.get(field, default)
    if not isinstance(value, bool):
        e.fail(field, f"expected true or false, got {value!r}")
    return value


def _length(e: Entry, field: str, default: float, *, positive: bool = False) -> float:
    value = e.table.get(field, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        e.fail(field, f"expected a number (m), got {value!r}")
    if value < 0 or (positive and value == 0):
        e.fail(field, f"must be {'positive' if positive else 'zero or more'} (m), got {value!r}")
    return float(value)


def _share(e: Entry, field: str, default: float, *, low_open: bool) -> float:
    value = e.table.get(field, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        e.fail(field, f"expected a share between 0 and 1, got {value!r}")
    if value > 1:
        what = "an opening larger than its body" if field == "opening" else "more than the body"
        e.fail(field, f"{value!r} is {what}: give a share of at most 1")
    if value < 0 or (low_open and value == 0):
        e.fail(field, f"must be {'above' if low_open else 'at least'} 0, got {value!r}")
    return float(value)


def parse_container(e: Entry) -> Container:
    """Read a ``[packagings.<key>.container]`` table (``e`` is that table's entry).

    Raises:
        DataFormatError: Naming the packaging entry and the field.
    """
    e.only(FIELDS)
    body = e.choice("body", BODIES, "container body")
    container = Container(
        body=body,
        wall=_length(e, "wall", WALL, positive=True),
        opening=_share(e, "opening", 1.0, low_open=False),
        opening_min=_length(e, "opening_min", 0.0),
        opening_at=e.choice("opening_at", OPENINGS, "opening position", "centre"),
        neck=_share(e, "neck", 1.0, low_open=True),
        rim=_length(e, "rim", 0.0),
        tippable=_boolean(e, "tippable", body != "bag"),
        scoopable=_boolean(e, "scoopable", False),
        droppable=_boolean(e, "droppable", body == "bag"),
        pour_back=_pour_back(e),
    )
    if body == "bag" and (container.tippable or container.scoopable):
        e.fail("body", "a bag keeps its content: it can be neither tippable nor scoopable")
    if container.scoopable and container.opening == 0:
        e.fail("scoopable", "a closed container (opening = 0) cannot be scooped from")
    if container.opening == 0 and container.opening_min > 0:
        e.fail("opening_min", "a closed container (opening = 0) has no opening width")
    if container.neck < 1 and container.opening >= 1:
        e.fail("neck", "a neck narrows the body to the opening: give an opening below 1")
    return container


def _pour_back(e: Entry) -> tuple[float, ...]:
    value = e.table.get("pour_back", list(POUR_BACK))
    numbers = (
        isinstance(value, list)
        and value
        and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in value
        )
    )
    if not numbers or any(v < 0 for v in value):
        e.fail("pour_back", f"expected a non-empty list of distances >= 0 (m), got {value!r}")
    return tuple(float(v) for v in value)


def packaging_container(e: Entry, key: str) -> Container | None:
    """The container model of packaging entry ``e`` (its table, or the default of ``key``)."""
    if "container" not in e.table:
        return DEFAULT_CONTAINERS.get(key)
    return parse_container(Entry(e.source, f"{e.entry}.container", e.table["container"]))


def form_phase(e: Entry, key: str) -> tuple[str, bool]:
    """A form entry's ``phase`` and ``carbonated`` (see the module docstring for defaults)."""
    phase = e.choice("phase", PHASES, "phase", "liquid" if key in LIQUID_KEYS else "powder")
    carbonated = _boolean(e, "carbonated", key in CARBONATED_KEYS)
    if carbonated and phase != "liquid":
        e.fail("carbonated", "only a liquid can be carbonated")
    return phase, carbonated


def check_package(
    container: Container, size: tuple[float, float, float], shape: str
) -> tuple[str, str] | None:
    """What is wrong with a package of ``size`` (m) built as ``container``: (field, message).

    ``field`` is the beverage's field to fix (``size``, ``shape``) or the container field
    (``opening_min``); ``None`` when the package can be built.
    """
    x, y, _ = size
    if container.body == "bag":
        return None
    wanted = "cylinder" if container.body == "cylinder" else "box"
    if shape != wanted:
        return "shape", f"a {container.body} container needs shape {wanted!r}, got {shape!r}"
    if container.body == "cylinder" and abs(x - y) > 1e-3:
        return "size", f"a cylinder needs x = y (its diameter), got {x} and {y} m"
    if min(x, y) <= 2 * container.wall:
        return "size", f"{min(x, y)} m is too small for {container.wall} m walls"
    inside = container.inside_width(size)
    width = container.opening_width(inside)
    if width > inside + 1e-9:
        return (
            "opening_min",
            f"the opening ({width:.4f} m) is larger than the body's inside ({inside:.4f} m)",
        )
    return None


def container_summary(container: Container) -> dict[str, Any]:
    """The model as a plain table (as the file would write it)."""
    return {
        "body": container.body,
        "wall": container.wall,
        "opening": container.opening,
        "opening_min": container.opening_min,
        "opening_at": container.opening_at,
        "neck": container.neck,
        "rim": container.rim,
        "tippable": container.tippable,
        "scoopable": container.scoopable,
        "droppable": container.droppable,
        "pour_back": list(container.pour_back),
    }

"""A cheap, deterministic top-down picture of the symbolic state (``render_mode="rgb_array"``).

The platform is seen from above with the robot at the bottom edge (platform frame: x away from
the robot is up, y to the robot's left is left). Each area is a coloured square; each object a
disc in its own colour (beverages in their catalogue colour), up to four per area; an object
inside a container is a small disc on it; the held object is drawn beside the robot base (the
dark disc at the origin). The cup's content shows as its inner disc (water light blue, a
beverage in its colour, both mixed half and half) and a white dot once mixed. After an
episode's end a green (success) or red (failure) frame surrounds the picture.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from kg.makedrink.model import Catalogue, Template
from kg.makedrink.predicates import State
from skillkg_env.execution import Executor
from skillkg_env.observation import SceneLayout

#: Frame size, px (square; a multiple of 16 so that video encoders take it unchanged).
FRAME_SIZE = 128
_BACKGROUND = (40, 40, 46)
_PLATFORM = (176, 146, 106)
_AREAS = ((214, 196, 150), (150, 190, 214), (170, 214, 160), (214, 160, 170), (200, 200, 200))
_TOOLS = ((235, 235, 235), (150, 150, 160), (205, 205, 120), (120, 120, 200))
_WATER = (120, 170, 235)
_ROBOT = (20, 20, 24)
_SUCCESS, _FAILURE = (40, 200, 60), (220, 40, 40)
_OFFSETS = ((-0.25, -0.25), (-0.25, 0.25), (0.25, -0.25), (0.25, 0.25))


def _rgb(value: object, fallback: tuple[int, int, int]) -> tuple[int, int, int]:
    if isinstance(value, (list, tuple)) and len(value) >= 3:
        return tuple(round(255 * min(max(float(v), 0.0), 1.0)) for v in value[:3])
    return fallback


class SymbolicRenderer:
    """Draws :class:`~kg.makedrink.predicates.State` pictures of one catalogue's scene.

    Args:
        catalogue: The make-drink knowledge (scene sizes, colours).
        layout: Its scene layout.
        size: Frame size, px.
    """

    def __init__(self, catalogue: Catalogue, layout: SceneLayout, size: int = FRAME_SIZE) -> None:
        self.catalogue, self.layout, self.size = catalogue, layout, size
        extents = {
            name: [float(v) for v in entity.properties.get("size", (0.2, 0.2))][:2]
            for name, entity in catalogue.scene.items()
            if name in layout.positions
        }
        self.extents = extents
        corners = [(0.0, 0.0)]
        for name, (x, y) in layout.positions.items():
            sx, sy = extents[name]
            corners += [(x - sx / 2, y - sy / 2), (x + sx / 2, y + sy / 2)]
        xs, ys = zip(*corners, strict=True)
        self.x_hi, self.y_hi = max(xs) + 0.05, max(ys) + 0.05
        span = max(self.x_hi - min(xs) + 0.05, self.y_hi - min(ys) + 0.05)
        self.scale = size / span  # px per m
        self.grid = np.mgrid[0:size, 0:size].astype(np.float32)
        self.background = self._background()

    def pixel(self, x: float, y: float) -> tuple[float, float]:
        """The (row, column) of a platform point, px."""
        return (self.x_hi - x) * self.scale, (self.y_hi - y) * self.scale

    def _disc(self, image: np.ndarray, centre: tuple[float, float], radius: float, colour) -> None:
        rows, cols = self.grid
        mask = (rows - centre[0]) ** 2 + (cols - centre[1]) ** 2 <= radius**2
        image[mask] = colour

    def _rect(self, image: np.ndarray, x: float, y: float, sx: float, sy: float, colour) -> None:
        top, left = self.pixel(x + sx / 2, y + sy / 2)
        bottom, right = self.pixel(x - sx / 2, y - sy / 2)
        r0, r1 = max(round(top), 0), min(round(bottom), self.size)
        c0, c1 = max(round(left), 0), min(round(right), self.size)
        image[r0:r1, c0:c1] = colour

    def _background(self) -> np.ndarray:
        image = np.empty((self.size, self.size, 3), np.uint8)
        image[:] = _BACKGROUND
        for name, (x, y) in self.layout.positions.items():
            if name not in self.layout.areas:
                self._rect(image, x, y, *self.extents[name], _PLATFORM)
        for k, name in enumerate(self.layout.areas):
            x, y = self.layout.positions[name]
            self._rect(image, x, y, *self.extents[name], _AREAS[k % len(_AREAS)])
        self._disc(image, self.pixel(0.0, 0.0), 0.05 * self.scale, _ROBOT)
        return image

    def _colour(self, slot: int, name: str) -> tuple[int, int, int]:
        key = name[:-2]
        if key in self.catalogue.beverages:
            return _rgb(self.catalogue.beverages[key].colour, _TOOLS[-1])
        entity = self.catalogue.objects.get(name)
        fallback = _TOOLS[slot % len(_TOOLS)]
        return _rgb(entity.properties.get("colour"), fallback) if entity else fallback

    def _content(self, state: State, container: str) -> tuple[int, int, int] | None:
        colours = []
        for substance in state.contents(container):
            key = substance[:-2]
            if key in self.catalogue.beverages:
                colours.append(_rgb(self.catalogue.beverages[key].colour, _WATER))
            else:
                colours.append(_WATER)
        if not colours:
            return None
        return tuple(int(v) for v in np.mean(np.array(colours), axis=0))

    def draw(self, task: Template, state: State, outcome: bool | None = None) -> np.ndarray:
        """The picture of ``state`` for ``task`` (``uint8 [size, size, 3]``).

        Args:
            task: The task (which beverages are in the scene).
            state: The symbolic state.
            outcome: ``True``/``False`` frames the picture green/red; ``None`` leaves it.
        """
        image = self.background.copy()
        radius = 0.04 * self.scale
        objects = [(slot, o) for slot, o in enumerate(self.layout.objects(task)) if o is not None]
        places = {
            o: sorted(f[2] for f in state.facts if f[0] == "at" and f[1] == o) for _, o in objects
        }
        drawn: dict[str, tuple[float, float]] = {}
        per_area: dict[str, int] = {}
        held = {f[1] for f in state.facts if f[0] == "holding"}
        for slot, name in objects:
            place = places[name][0] if places[name] else None
            if name in held or place not in self.layout.positions:
                continue
            x, y = self.layout.positions[place]
            k = per_area.get(place, 0)
            per_area[place] = k + 1
            sx, sy = self.extents[place]
            dx, dy = _OFFSETS[k % len(_OFFSETS)]
            drawn[name] = self.pixel(x + dx * sx, y + dy * sy)
            self._disc(image, drawn[name], radius, self._colour(slot, name))
        for _, name in objects:
            content = self._content(state, name)
            if name in drawn and content is not None and name in self.layout.tools:
                self._disc(image, drawn[name], radius * 0.6, content)
                if ("mixed", name) in state.facts:
                    self._disc(image, drawn[name], radius * 0.2, (255, 255, 255))
        for slot, name in objects:
            place = places[name][0] if places[name] else None
            if name in held:
                centre = self.pixel(0.08, 0.0)
                self._disc(image, centre, radius * 1.2, _ROBOT)
                self._disc(image, centre, radius, self._colour(slot, name))
            elif place in drawn:
                self._disc(image, drawn[place], radius * 0.45, self._colour(slot, name))
        if outcome is not None:
            colour = _SUCCESS if outcome else _FAILURE
            image[:3], image[-3:], image[:, :3], image[:, -3:] = colour, colour, colour, colour
        return image


class EpisodeFrames:
    """An environment's ``rgb_array`` frames: its executor's picture, else the symbolic one.

    Args:
        env_id: Named in the warning when no render mode was chosen.
        catalogue: The environment's catalogue.
        layout: The environment's scene layout.
        executor: The environment's execution backend (physics draws the MuJoCo scene).
    """

    def __init__(
        self, env_id: str, catalogue: Catalogue, layout: SceneLayout, executor: Executor
    ) -> None:
        self.env_id = env_id
        self.catalogue, self.layout, self.executor = catalogue, layout, executor
        self._symbolic: SymbolicRenderer | None = None

    def frame(
        self, render_mode: str | None, task: Template, state: State, outcome: bool | None
    ) -> np.ndarray | None:
        """The frame of ``render_mode="rgb_array"`` (warns and returns ``None`` otherwise)."""
        if render_mode is None:
            gym.logger.warn(f"{self.env_id}: render() needs render_mode='rgb_array' at make()")
            return None
        frame = self.executor.render()
        if frame is not None:
            return frame
        if self._symbolic is None:
            self._symbolic = SymbolicRenderer(self.catalogue, self.layout)
        return self._symbolic.draw(task, state, outcome)

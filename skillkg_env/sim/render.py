"""Offscreen pictures and videos of a world (``mujoco.Renderer``, the scene's named cameras).

``MUJOCO_GL`` must be set before mujoco is first imported (importing
:mod:`skillkg_env.sim` sets it to ``egl`` unless the caller chose another backend).
:class:`VideoRecorder` is a step observer: handed to the primitives, it grabs a frame every
``1 / fps`` seconds of *simulated* time, so a video plays at real speed whatever the wall time.
"""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import mujoco
import numpy as np

from skillkg_env.sim.world.scene import FRONT_CAMERA

WIDTH = 640  # px, the scene's offscreen buffer width
HEIGHT = 480  # px
VIDEO_FPS = 15  # frames per second of simulated time


class FrameRenderer:
    """Renders RGB frames of a model from one of its cameras.

    Args:
        model: The compiled scene.
        camera: A camera name of the scene (``front``, ``top``, ``side``).
        width: Image width, px (at most the model's offscreen width).
        height: Image height, px.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        camera: str = FRONT_CAMERA,
        width: int = WIDTH,
        height: int = HEIGHT,
    ) -> None:
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera) < 0:
            raise ValueError(f"the scene has no camera named {camera!r}")
        self.camera = camera
        self._renderer = mujoco.Renderer(model, height=height, width=width)

    def frame(self, data: mujoco.MjData) -> np.ndarray:
        """The picture of ``data``, ``uint8 [height, width, 3]``."""
        self._renderer.update_scene(data, camera=self.camera)
        return self._renderer.render().copy()

    def close(self) -> None:
        """Release the GL context."""
        self._renderer.close()


class VideoRecorder:
    """Collects frames at a fixed rate of simulated time (a step observer).

    Args:
        model: The compiled scene.
        fps: Frames per second of simulated time.
        camera: The camera to film from.
    """

    def __init__(self, model: mujoco.MjModel, fps: int = VIDEO_FPS, camera: str = FRONT_CAMERA):
        self.fps = fps
        self.frames: list[np.ndarray] = []
        self._renderer = FrameRenderer(model, camera)
        self._next = 0.0

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Grab a frame when the next frame time has come (called after physics steps)."""
        if data.time + 1e-9 >= self._next:
            self.frames.append(self._renderer.frame(data))
            self._next = data.time + 1.0 / self.fps

    def snapshot(self, data: mujoco.MjData) -> np.ndarray:
        """A frame of ``data`` now, outside the fixed rate (e.g. the final state)."""
        return self._renderer.frame(data)

    def save(self, path: str | Path) -> Path:
        """Write the frames as an H.264 video (imageio-ffmpeg); returns the path."""
        if not self.frames:
            raise ValueError("no frames were recorded")
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with imageio.get_writer(path, fps=self.fps, codec="libx264", macro_block_size=8) as out:
            for frame in self.frames:
                out.append_data(frame)
        return path

    def close(self) -> None:
        """Release the GL context."""
        self._renderer.close()


def save_png(frame: np.ndarray, path: str | Path) -> Path:
    """Write one frame as a PNG; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    imageio.imwrite(path, frame)
    return path

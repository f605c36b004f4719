"""Videos of physics-twin episodes: MuJoCo's offscreen renderer, a fixed overhead camera, .mp4 or .gif.

Rendering needs an OpenGL backend that works without a display.  MuJoCo picks
its own from ``MUJOCO_GL`` when it is first imported, which may be too early
or unset, so :func:`gl_context` chooses here: the backend ``MUJOCO_GL`` names
(``egl``, ``osmesa`` or ``glfw``), then EGL (Mesa's ``libEGL``), then OSMesa;
if none works it raises :class:`NoGLBackend` saying what each attempt said.

The camera is fixed and looks down at the whole arena: its target and distance
come from the bounding box of the world's geoms (the walls), so every
warehouse map, whatever its size, fills the frame.  A camera defined in the
model may be used instead by name.

:class:`VideoWriter` follows a physics-twin environment like the recorder
does (an engine observer, and a control listener of the domain): a frame when
an episode starts and every ``control_every`` control periods, each written at
once (ffmpeg for ``.mp4``, an incremental GIF writer for ``.gif``), so memory
stays bounded.
"""

from __future__ import annotations

import importlib
import math
import os
from pathlib import Path

import mujoco
import numpy as np

from twin.viz.observer import EngineObserver

BACKENDS = ("egl", "osmesa")
FORMATS = (".mp4", ".gif")
FRAMING = 0.98  # camera distance over the one that just fits the walls (perspective leaves a margin anyway)


class NoGLBackend(RuntimeError):
    """No OpenGL backend for offscreen rendering works on this machine."""


def gl_context(width: int, height: int):
    """A current offscreen OpenGL context of at least width x height, from the first backend that works."""
    wanted = os.environ.get("MUJOCO_GL", "").strip().lower()
    order = ([wanted] if wanted in (*BACKENDS, "glfw") else []) + [b for b in BACKENDS if b != wanted]
    tried = []
    for name in order:
        try:
            context = importlib.import_module(f"mujoco.{name}").GLContext(width, height)
            context.make_current()
            return context
        except Exception as exc:  # each backend fails in its own way (ImportError, OSError, RuntimeError...)
            tried.append(f"{name}: {exc or type(exc).__name__}")
    raise NoGLBackend("no OpenGL backend for offscreen rendering works here (" + "; ".join(tried) + "). "
                      "Install Mesa's EGL (libegl1) or OSMesa (libosmesa6), or set MUJOCO_GL to a backend that works.")


def world_bounds(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) corners of the axis-aligned box around the world body's geoms, planes excluded."""
    lows, highs = [], []
    for g in range(model.ngeom):
        if model.geom_bodyid[g] != 0 or model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
            continue
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, model.geom_quat[g])
        rot = rot.reshape(3, 3)
        centre = model.geom_pos[g] + rot @ model.geom_aabb[g][:3]
        half = np.abs(rot) @ model.geom_aabb[g][3:]
        lows.append(centre - half)
        highs.append(centre + half)
    if not lows:
        c, e = np.asarray(model.stat.center), float(model.stat.extent)
        return c - e / 2, c + e / 2
    return np.min(lows, axis=0), np.max(highs, axis=0)


def overhead_camera(model: mujoco.MjModel, aspect: float, elevation: float = -62.0,
                    azimuth: float = 90.0) -> mujoco.MjvCamera:
    """A fixed camera looking down (``elevation`` degrees) at the middle of the arena, framing all of it."""
    low, high = world_bounds(model)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = [(low[0] + high[0]) / 2, (low[1] + high[1]) / 2, 0.0]
    camera.elevation, camera.azimuth = elevation, azimuth
    half_fovy = math.radians(model.vis.global_.fovy) / 2
    tilt = math.radians(-elevation)
    x_extent, y_extent = high[0] - low[0], high[1] - low[1]
    looking_along_y = abs(math.sin(math.radians(azimuth))) > 0.5
    across, along = (x_extent, y_extent) if looking_along_y else (y_extent, x_extent)
    seen_height = along * math.sin(tilt) + high[2] * math.cos(tilt)  # the arena's extent across the image rows
    fit = max(across / aspect, seen_height) / (2 * math.tan(half_fovy))
    camera.distance = FRAMING * fit + along * math.cos(tilt) / 2  # from the middle: the near half looms larger
    return camera


class FrameRenderer:
    """Renders a model's scene from a fixed camera into RGB arrays (height x width x 3, uint8)."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, width: int = 640, height: int = 360,
                 camera: str | None = None, shadows: bool = True) -> None:
        if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
            raise ValueError(f"frame {width}x{height} is larger than the model's offscreen buffer "
                             f"{model.vis.global_.offwidth}x{model.vis.global_.offheight} (<visual><global offwidth>)")
        self.model, self.data = model, data
        self.width, self.height = width, height
        self.context = gl_context(width, height)
        self.scene = mujoco.MjvScene(model, maxgeom=10000)
        self.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = shadows  # software GL: shadows double a frame's cost
        self.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        self.option = mujoco.MjvOption()
        self.gpu = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.gpu)
        if camera is None:
            self.camera = overhead_camera(model, width / height)
        else:
            cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
            if cam_id < 0:
                names = [model.camera(k).name for k in range(model.ncam)]
                raise ValueError(f"the model has no camera {camera!r} (it has {names or 'none'})")
            self.camera = mujoco.MjvCamera()
            self.camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
            self.camera.fixedcamid = cam_id
        self.viewport = mujoco.MjrRect(0, 0, width, height)
        self._pixels = np.empty((height, width, 3), dtype=np.uint8)

    def render(self) -> np.ndarray:
        self.context.make_current()
        mujoco.mjv_updateScene(self.model, self.data, self.option, None, self.camera,
                               mujoco.mjtCatBit.mjCAT_ALL, self.scene)
        mujoco.mjr_render(self.viewport, self.scene, self.gpu)
        mujoco.mjr_readPixels(self._pixels, None, self.viewport, self.gpu)
        return np.flipud(self._pixels).copy()  # OpenGL's rows run bottom-up

    def close(self) -> None:
        self.gpu.free()
        self.context.free()


def _writer(path: Path, fps: float):
    import imageio.v2 as imageio

    if path.suffix == ".mp4":
        return imageio.get_writer(path, format="FFMPEG", fps=fps, codec="libx264", quality=7, macro_block_size=8)
    return imageio.get_writer(path, format="GIF-PIL", mode="I", duration=1.0 / fps, loop=0)


class VideoWriter(EngineObserver):
    """Frames of a twin environment's episodes, from the overhead camera, to ``.mp4`` or ``.gif`` as they come.

    ``control_every``: a frame every K control periods (plus one at each episode's start); ``every``: of
    the episodes run while attached, film the first and then every K-th; ``speed``: how many times faster
    than real time the video plays.
    """

    def __init__(self, path: str | Path, env, control_every: int = 4, every: int = 1, width: int = 640,
                 height: int = 360, speed: float = 4.0, camera: str | None = None, shadows: bool = False) -> None:
        self.path = Path(path)
        if self.path.suffix not in FORMATS:
            raise ValueError(f"a video file must end in {' or '.join(FORMATS)}, got {self.path.name!r}")
        if getattr(env, "fidelity", "abstract") != "physics":
            raise ValueError(f"videos are rendered from the physics twin; {env.scenario_id!r} runs at the abstract "
                             "fidelity here (use fidelity='physics', e.g. --fidelity physics)")
        for name, k in (("control_every", control_every), ("every", every)):
            if k < 1:
                raise ValueError(f"video {name} must be at least 1, got {k}")
        self.env, self.domain = env, env.domain
        self.control_every, self.every = control_every, every
        arena = env.domain.arena
        self.renderer = FrameRenderer(arena.model, arena.data, width, height, camera, shadows)
        self.fps = speed / (control_every * arena.sim.control_dt)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._out = _writer(self.path, self.fps)
        self.frames = 0
        self.filmed = 0  # episodes
        self._seen = 0
        self._since = 0

    # -- engine observer and control listener ------------------------------------------------------

    def _follow_physics(self, on: bool) -> None:
        listeners = self.domain.control_listeners
        if on and self.after_control not in listeners:
            listeners.append(self.after_control)
        elif not on and self.after_control in listeners:
            listeners.remove(self.after_control)

    def episode_started(self, engine) -> None:
        filming = self._seen % self.every == 0
        self._seen += 1
        self._follow_physics(filming)
        if filming:
            self.filmed += 1
            self._since = 0
            self.capture()

    def macro_started(self, engine, agent: int) -> None:
        pass

    def after_tick(self, engine, reward: float) -> None:
        pass

    def after_control(self) -> None:
        self._since += 1
        if self._since >= self.control_every:
            self._since = 0
            self.capture()

    # -- frames --------------------------------------------------------------------------------------

    def capture(self) -> None:
        """Render the scene now and append the frame to the file."""
        self._out.append_data(self.renderer.render())
        self.frames += 1

    def summary(self) -> str:
        return f"filmed {self.filmed} episode(s), {self.frames} frames at {self.fps:.1f} fps, to {self.path}"

    def close(self) -> None:
        self.detach()
        self._out.close()
        self.renderer.close()

"""Frames and video of a run: offscreen MuJoCo rendering, an overlay, H.264 MP4. I/O only.

Frames are taken from the run's own recorded states at the video's rate (the state at the
sample nearest each frame time is put back into MuJoCo for its kinematics only), so a video
never comes from a second simulation. Rendering is offscreen: EGL by default on a machine with
no display, OSMesa as the fallback; when neither works :class:`RenderingError` says so.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pendsim.errors import InputError
from pendsim.files import atomic_path

if TYPE_CHECKING:  # MuJoCo is imported where frames are made, so the CLI starts fast
    import mujoco

    from pendsim.simulate import Trajectory

DEFAULT_FPS = 30
DEFAULT_SIZE = (640, 480)  # width, height in pixels
DEFAULT_CAMERA = "track"


class RenderingError(RuntimeError):
    """Offscreen OpenGL could not be had (neither EGL nor OSMesa)."""


def cameras(model: mujoco.MjModel) -> tuple[str, ...]:
    """The model's named cameras."""
    return tuple(model.camera(i).name for i in range(model.ncam))


def check_camera(model: mujoco.MjModel, camera: str, *, name: str = "camera") -> None:
    """``InputError`` (naming the argument ``name``) listing the model's cameras unless
    ``camera`` is one of them."""
    if camera not in cameras(model):
        raise InputError(f"unknown {name} {camera!r}; expected one of: {', '.join(cameras(model))}")


def check_size(size: Sequence[int], *, name: str = "size") -> tuple[int, int]:
    """``(width, height)``: positive and even (H.264's 4:2:0 sampling needs even sides)."""
    width, height = (int(v) for v in size)
    if width <= 0 or height <= 0 or width % 2 or height % 2:
        raise InputError(f"{name} must be two positive even numbers WxH; got {width}x{height}")
    return width, height


def parse_size(text: str, *, name: str = "size") -> tuple[int, int]:
    """``"640x480"`` → ``(640, 480)``; ``InputError`` (naming ``name``) for anything else."""
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.isdigit() for p in parts):
        raise InputError(f"{name} must look like WIDTHxHEIGHT, e.g. 640x480; got {text!r}")
    return check_size((int(parts[0]), int(parts[1])), name=name)


def _renderer(model: mujoco.MjModel, width: int, height: int) -> mujoco.Renderer:
    # MuJoCo picks its GL backend from MUJOCO_GL when first imported; pendsim sets EGL there
    # when there is no display. If EGL cannot start, OSMesa is tried before giving up.
    import mujoco

    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    try:
        return mujoco.Renderer(model, height, width)
    except Exception as first:
        try:
            from mujoco import osmesa
            from mujoco.rendering.classic import gl_context

            gl_context.GLContext = osmesa.GLContext
            return mujoco.Renderer(model, height, width)
        except Exception as second:
            raise RenderingError(
                f"offscreen rendering failed with MUJOCO_GL={os.environ.get('MUJOCO_GL', '')!r}"
                f" ({type(first).__name__}: {first}) and with OSMesa ({second}); install "
                "Mesa's EGL or OSMesa libraries"
            ) from None


def _font(size: int):
    from PIL import ImageFont

    return ImageFont.load_default(size=size)


def _overlay(frame: np.ndarray, lines: Sequence[str]) -> np.ndarray:
    from PIL import Image, ImageDraw

    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    size = max(12, frame.shape[0] // 30)
    font = _font(size)
    y = size // 2
    for line in lines:
        draw.text((size // 2 + 1, y + 1), line, fill=(0, 0, 0), font=font)
        draw.text((size // 2, y), line, fill=(255, 255, 255), font=font)
        y += int(size * 1.3)
    return np.asarray(image)


def frame_times(duration: float, fps: int) -> np.ndarray:
    """``0, 1/fps, …`` up to ``duration``: ``floor(duration·fps) + 1`` frames."""
    return np.arange(int(np.floor(duration * fps + 1e-9)) + 1) / fps


def render_frames(
    model: mujoco.MjModel,
    trajectory: Trajectory,
    *,
    fps: int = DEFAULT_FPS,
    size: Sequence[int] = DEFAULT_SIZE,
    camera: str = DEFAULT_CAMERA,
    title: str = "",
    input_unit: str = "",
) -> np.ndarray:
    """Frames ``(nframe, height, width, 3)`` uint8 of ``trajectory``, overlay included."""
    import mujoco
    from tqdm import tqdm

    from pendsim.mjstate import StateMap

    check_camera(model, camera)
    width, height = check_size(size)
    if fps <= 0:
        raise InputError(f"fps must be a positive integer; got {fps}")
    times = trajectory["time"]
    states = trajectory.states
    u = trajectory["u"]
    data = mujoco.MjData(model)
    names = StateMap.of(model)
    renderer = _renderer(model, width, height)
    frames = []
    wanted = frame_times(times[-1] - times[0], fps) + times[0]
    indices = np.clip(np.searchsorted(times, wanted - 1e-9), 0, len(times) - 1)
    progress = tqdm(
        indices,
        desc="rendering",
        unit="frame",
        delay=2.0,
        disable=not sys.stderr.isatty(),
        leave=False,
    )
    try:
        for index in progress:
            names.set(data, states[index], [u[index]])
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=camera)
            lines = [f"t = {times[index]:6.2f} s", f"u = {u[index]:+7.2f} {input_unit}"]
            if title:
                lines.insert(0, title)
            frames.append(_overlay(renderer.render(), lines))
    finally:
        renderer.close()
    return np.stack(frames)


def write_video(frames: np.ndarray, target: str | os.PathLike, *, fps: int = DEFAULT_FPS) -> Path:
    """H.264 MP4 (yuv420p, what browsers play) through mediapy and imageio-ffmpeg's binary;
    written to a temporary file and renamed."""
    import imageio_ffmpeg
    import mediapy

    mediapy.set_ffmpeg(imageio_ffmpeg.get_ffmpeg_exe())
    with atomic_path(target) as temporary:
        mediapy.write_video(temporary, frames, fps=fps, codec="h264")
    return Path(target)


def read_video(path: str | os.PathLike) -> tuple[dict, np.ndarray]:
    """Decode an MP4 with imageio-ffmpeg's binary: ``({"codec", "pix_fmt", "size", "fps"},
    frames (n, height, width, 3) uint8)``."""
    import re
    import subprocess

    import imageio_ffmpeg

    exe = imageio_ffmpeg.get_ffmpeg_exe()
    probe = subprocess.run(
        [exe, "-hide_banner", "-i", str(path)], capture_output=True, text=True, check=False
    ).stderr
    match = re.search(
        r"Video: (\w+)[^,]*, (\w+)[^,]*(?:\([^)]*\))?, (\d+)x(\d+).*?([\d.]+) fps", probe
    )
    if match is None:
        raise InputError(f"{path} holds no readable video stream")
    codec, pix_fmt, width, height, fps = match.groups()
    raw = subprocess.run(
        [exe, "-v", "error", "-i", str(path), "-f", "rawvideo", "-pix_fmt", "rgb24", "pipe:1"],
        capture_output=True,
        check=True,
    ).stdout
    width, height = int(width), int(height)
    frames = np.frombuffer(raw, np.uint8).reshape(-1, height, width, 3)
    return {"codec": codec, "pix_fmt": pix_fmt, "size": (width, height), "fps": float(fps)}, frames

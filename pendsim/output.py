"""Writing a run to disk: its CSV, its figure and its video, each file atomically (see
:mod:`pendsim.files`)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from pendsim import plots, render
from pendsim.files import atomic_path
from pendsim.simulate import Trajectory


def write_csv(trajectory: Trajectory, target: str | os.PathLike) -> Path:
    """``trajectory`` as CSV: one header row naming the columns, full float precision."""
    with atomic_path(target) as temporary:
        np.savetxt(
            temporary,
            trajectory.data,
            delimiter=",",
            header=",".join(trajectory.columns),
            comments="",
            fmt="%.17g",
        )
    return Path(target)


def write_run(
    result,
    directory: str | os.PathLike,
    *,
    video: bool = True,
    plot: bool = True,
    fps: int = render.DEFAULT_FPS,
    size: tuple[int, int] = render.DEFAULT_SIZE,
    camera: str = render.DEFAULT_CAMERA,
) -> dict[str, Path]:
    """Write a scenario result's ``trajectory.csv``, ``plot.png`` and ``video.mp4`` into
    ``directory`` (each atomically); returns the paths written by kind."""
    directory = Path(directory)
    scenario, rig = result.scenario, result.rig
    model = rig.build_model(result.plant_params)
    title = f"{rig.name} / {scenario.name}"
    written = {"csv": write_csv(result.trajectory, directory / "trajectory.csv")}
    if plot:
        limit = float(np.max(np.abs(model.actuator(rig.actuator).ctrlrange)))
        written["plot"] = plots.plot_run(
            result.trajectory,
            directory / "plot.png",
            title=title,
            units={j.name: j.unit for j in rig.joints},
            input_unit=rig.input_unit,
            input_limit=limit,
        )
    if video:
        frames = render.render_frames(
            model,
            result.trajectory,
            fps=fps,
            size=size,
            camera=camera,
            title=title,
            input_unit=rig.input_unit,
        )
        written["video"] = render.write_video(frames, directory / "video.mp4", fps=fps)
    return written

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
    return write_trajectory(
        result.trajectory,
        directory,
        rig=result.rig,
        params=result.plant_params,
        title=f"{result.rig.name} / {result.scenario.name}",
        video=video,
        plot=plot,
        fps=fps,
        size=size,
        camera=camera,
    )


def write_trajectory(
    trajectory: Trajectory,
    directory: str | os.PathLike,
    *,
    rig,
    params,
    title: str,
    video: bool = True,
    plot: bool = True,
    fps: int = render.DEFAULT_FPS,
    size: tuple[int, int] = render.DEFAULT_SIZE,
    camera: str = render.DEFAULT_CAMERA,
) -> dict[str, Path]:
    """A run of ``rig`` with ``params`` as :func:`write_run` writes it, titled ``title``."""
    directory = Path(directory)
    model = rig.build_model(params)
    written = {"csv": write_csv(trajectory, directory / "trajectory.csv")}
    if plot:
        limit = float(np.max(np.abs(model.actuator(rig.actuator).ctrlrange)))
        written["plot"] = plots.plot_run(
            trajectory,
            directory / "plot.png",
            title=title,
            units={j.name: j.unit for j in rig.joints},
            input_unit=rig.input_unit,
            input_limit=limit,
        )
    if video:
        frames = render.render_frames(
            model,
            trajectory,
            fps=fps,
            size=size,
            camera=camera,
            title=title,
            input_unit=rig.input_unit,
        )
        written["video"] = render.write_video(frames, directory / "video.mp4", fps=fps)
    return written

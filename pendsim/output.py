"""Writing results to disk: every file goes to a temporary name in its directory first and is
renamed when complete, so an interrupted run never leaves a half-written file."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from pendsim.simulate import Trajectory


def prepare_directory(directory: str | os.PathLike) -> Path:
    """Create ``directory`` if needed and check it can be written; ``ValueError`` otherwise."""
    path = Path(directory)
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".pendsim-probe-"):
            pass
    except OSError as error:
        raise ValueError(f"--out {str(path)!r} cannot be written: {error.strerror}") from None
    return path


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; rename it onto ``target`` on success."""
    target = Path(target)
    handle, name = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.name}.", suffix=target.suffix
    )
    os.close(handle)
    temporary = Path(name)
    try:
        yield temporary
        # mkstemp makes the file private (0600); give it the mode a plain open() would
        umask = os.umask(0)
        os.umask(umask)
        temporary.chmod(0o666 & ~umask)
        os.replace(temporary, target)
    finally:
        temporary.unlink(missing_ok=True)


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
    fps: int | None = None,
    size=None,
    camera: str | None = None,
) -> dict[str, Path]:
    """Write a scenario result's ``trajectory.csv``, ``plot.png`` and ``video.mp4`` into
    ``directory`` (each atomically); returns the paths written by kind."""
    from pendsim import plots, render, systems

    directory = Path(directory)
    scenario = result.scenario
    rig = systems.get(scenario.system)
    model = rig.build_model(result.plant_params)
    title = f"{scenario.system} / {scenario.name}"
    written = {"csv": write_csv(result.trajectory, directory / "trajectory.csv")}
    if plot:
        limit = float(np.max(np.abs(model.actuator(rig.ACTUATOR).ctrlrange)))
        written["plot"] = plots.plot_run(
            result.trajectory,
            directory / "plot.png",
            title=title,
            input_unit=rig.INPUT_UNIT,
            input_limit=limit,
        )
    if video:
        fps = render.DEFAULT_FPS if fps is None else fps
        frames = render.render_frames(
            model,
            result.trajectory,
            fps=fps,
            size=size or render.DEFAULT_SIZE,
            camera=camera or render.DEFAULT_CAMERA,
            title=title,
            input_unit=rig.INPUT_UNIT,
        )
        written["video"] = render.write_video(frames, directory / "video.mp4", fps=fps)
    return written

"""One PNG figure per run: states, input with its limits, estimates, references. I/O only."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from pendsim.output import atomic_path
from pendsim.simulate import Trajectory

FIGURE_SIZE = (10.0, 8.0)  # inches
DPI = 100  # so the PNG is 1000×800 px


def _unit(joint: str) -> str:
    return "m" if joint == "slider" else "rad"


def plot_run(
    trajectory: Trajectory,
    target: str | os.PathLike,
    *,
    title: str,
    input_unit: str,
    input_limit: float,
) -> Path:
    """Write the run's figure to ``target`` (PNG): positions, velocities and the input."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = trajectory["time"]
    names = trajectory.state_names
    joints = names[: len(names) // 2]
    columns = set(trajectory.columns)
    fig, axes = plt.subplots(3, 1, figsize=FIGURE_SIZE, dpi=DPI, sharex=True)
    for joint in joints:
        (line,) = axes[0].plot(t, trajectory[joint], label=f"{joint} ({_unit(joint)})")
        if f"{joint}_hat" in columns:
            axes[0].plot(
                t,
                trajectory[f"{joint}_hat"],
                "--",
                color=line.get_color(),
                lw=1,
                label=f"{joint} estimate",
            )
        if f"{joint}_linear" in columns:
            axes[0].plot(
                t,
                trajectory[f"{joint}_linear"],
                ":",
                color=line.get_color(),
                lw=1.5,
                label=f"{joint} linear model",
            )
        (line,) = axes[1].plot(
            t, trajectory[f"{joint}_dot"], label=f"{joint}_dot ({_unit(joint)}/s)"
        )
        if f"{joint}_dot_hat" in columns:
            axes[1].plot(
                t,
                trajectory[f"{joint}_dot_hat"],
                "--",
                color=line.get_color(),
                lw=1,
                label=f"{joint}_dot estimate",
            )
    if np.any(trajectory["r"] != 0):
        axes[0].plot(t, trajectory["r"], "k-.", lw=1, label="reference (m)")
    axes[0].set_ylabel("position (m, rad)")
    axes[1].set_ylabel("velocity (m/s, rad/s)")
    axes[2].plot(t, trajectory["u"], label="applied")
    if np.any(trajectory["u_cmd"] != trajectory["u"]):
        axes[2].plot(t, trajectory["u_cmd"], "--", lw=1, label="asked for")
    for level in (-input_limit, input_limit):
        axes[2].axhline(level, color="r", lw=0.8, ls=":")
    axes[2].set_ylabel(f"input ({input_unit})")
    axes[2].set_xlabel("time (s)")
    for axis in axes:
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right", fontsize=8, ncol=2)
    fig.suptitle(title)
    fig.tight_layout()
    with atomic_path(target) as temporary:
        fig.savefig(temporary, format="png")
    plt.close(fig)
    return Path(target)


def plot_free_response(
    t: np.ndarray,
    angles: dict[str, np.ndarray],
    target,
    *,
    measured: tuple[np.ndarray, dict[str, np.ndarray]] | None = None,
    title: str,
) -> Path:
    """θ1 and θ2 of a free response (and a measured one), to ``target`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=FIGURE_SIZE, dpi=DPI, sharex=True)
    for axis, name in zip(axes, ("theta1", "theta2"), strict=True):
        axis.plot(t, angles[name], label=f"{name}, MuJoCo")
        if measured is not None:
            axis.plot(measured[0], measured[1][name], "--", label=f"{name}, measured")
        axis.set_ylabel(f"{name} (rad)")
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right")
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(title)
    fig.tight_layout()
    with atomic_path(target) as temporary:
        fig.savefig(temporary, format="png")
    plt.close(fig)
    return Path(target)

"""One PNG figure per run: states, input with its limits, estimates, references. I/O only."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from pendsim.files import atomic_path
from pendsim.simulate import Trajectory

FIGURE_SIZE = (10.0, 8.0)  # inches
DPI = 100  # so the PNG is 1000×800 px


# Columns drawn over a state, in its colour: (column suffix, line style, width, legend).
OVERLAYS = (("_hat", "--", 1.0, "estimate"), ("_linear", ":", 1.5, "linear model"))


def save_figure(fig, target: str | os.PathLike, title: str) -> Path:
    """Title, layout, then the PNG written atomically; the figure is closed either way."""
    import textwrap

    import matplotlib.pyplot as plt

    try:
        width = int(fig.get_figwidth() * 11)  # characters of the title font per line
        fig.suptitle("\n".join(textwrap.wrap(title, width)))
        fig.tight_layout()
        with atomic_path(target) as temporary:
            fig.savefig(temporary, format="png")
    finally:
        plt.close(fig)
    return Path(target)


def plot_run(
    trajectory: Trajectory,
    target: str | os.PathLike,
    *,
    title: str,
    units: Mapping[str, str],
    input_unit: str,
    input_limit: float,
) -> Path:
    """Write the run's figure to ``target`` (PNG): positions, velocities and the input.

    ``units`` gives each joint's position unit (``"m"`` or ``"rad"``).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = trajectory["time"]
    names = trajectory.state_names
    joints = names[: len(names) // 2]
    columns = set(trajectory.columns)
    fig, axes = plt.subplots(3, 1, figsize=FIGURE_SIZE, dpi=DPI, sharex=True)
    for joint in joints:
        for axis, name, unit in (
            (axes[0], joint, units[joint]),
            (axes[1], f"{joint}_dot", f"{units[joint]}/s"),
        ):
            (line,) = axis.plot(t, trajectory[name], label=f"{name} ({unit})")
            for suffix, style, width, what in OVERLAYS:  # whatever the run recorded beside it
                if f"{name}{suffix}" in columns:
                    axis.plot(
                        t,
                        trajectory[f"{name}{suffix}"],
                        style,
                        color=line.get_color(),
                        lw=width,
                        label=f"{name} {what}",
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
    return save_figure(fig, target, title)


def plot_free_response(
    t: np.ndarray,
    angles: dict[str, np.ndarray],
    target,
    *,
    measured: tuple[np.ndarray, dict[str, np.ndarray]] | None = None,
    fitted: tuple[np.ndarray, dict[str, np.ndarray]] | None = None,
    title: str,
) -> Path:
    """Every angle of a free response (and a fitted model's and a measured one), to
    ``target`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(
        len(angles), 1, figsize=FIGURE_SIZE, dpi=DPI, sharex=True, squeeze=False
    )
    for axis, name in zip(axes[:, 0], angles, strict=True):
        axis.plot(t, angles[name], label=f"{name}, MuJoCo" + (", nominal" if fitted else ""))
        if fitted is not None:
            axis.plot(fitted[0], fitted[1][name], label=f"{name}, MuJoCo, fitted")
        if measured is not None:
            axis.plot(measured[0], measured[1][name], "--", label=f"{name}, measured")
        axis.set_ylabel(f"{name} (rad)")
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right")
    axes[-1, 0].set_xlabel("time (s)")
    return save_figure(fig, target, title)


def plot_identification(
    time: np.ndarray,
    recorded: Mapping[str, np.ndarray],
    nominal: Mapping[str, np.ndarray],
    fitted: Mapping[str, np.ndarray],
    u: np.ndarray,
    target,
    *,
    units: Mapping[str, str],
    input_unit: str,
    title: str,
) -> Path:
    """Each encoder as recorded, as the nominal model reads it and as the fitted one does,
    over the recorded input, to ``target`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sensors = list(recorded)
    fig, axes = plt.subplots(len(sensors) + 1, 1, figsize=FIGURE_SIZE, dpi=DPI, sharex=True)
    for axis, name in zip(axes, sensors, strict=False):
        axis.step(time, recorded[name], where="post", color="0.3", lw=1.0, label="recorded")
        axis.plot(time, nominal[name], "--", lw=1.2, label="nominal model")
        axis.plot(time, fitted[name], lw=1.2, label="fitted model")
        axis.set_ylabel(f"{name} ({units[name]})")
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right")
    axes[-1].step(time, u, where="post", color="tab:green")
    axes[-1].set_ylabel(f"u ({input_unit})")
    axes[-1].set_xlabel("time (s)")
    axes[-1].grid(True, alpha=0.3)
    return save_figure(fig, target, title)


def plan_figure(
    plan,
    target: str | os.PathLike,
    *,
    title: str,
    units: Mapping[str, str],
    input_unit: str,
    input_limit: float,
) -> Path:
    """A plan's positions, velocities and input, with the input limit and (on a cart rig) the
    rail allowance drawn, to ``target`` (PNG). ``units`` gives each joint's position unit."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = plan.time
    n = plan.states.shape[1] // 2
    joints = list(units)
    fig, axes = plt.subplots(3, 1, figsize=FIGURE_SIZE, dpi=DPI, sharex=True)
    for i, joint in enumerate(joints):
        unit = units[joint]
        axes[0].plot(t, plan.states[:, i], label=f"{joint} ({unit})")
        axes[1].plot(t, plan.states[:, n + i], label=f"{joint}_dot ({unit}/s)")
    if plan.spec.x_max is not None:
        for level in (-plan.spec.x_max, plan.spec.x_max):
            axes[0].axhline(level, color="r", lw=0.8, ls=":")
        axes[0].plot([], [], "r:", lw=0.8, label=f"cart allowance ±{plan.spec.x_max:g} m")
    axes[2].step(t, plan.inputs, where="post", label="planned input")
    for level in (-input_limit, input_limit):
        axes[2].axhline(level, color="r", lw=0.8, ls=":")
    axes[2].plot([], [], "r:", lw=0.8, label=f"limit ±{input_limit:g} {input_unit}")
    axes[0].set_ylabel("position (m, rad)")
    axes[1].set_ylabel("velocity (m/s, rad/s)")
    axes[2].set_ylabel(f"input ({input_unit})")
    axes[2].set_xlabel("time (s)")
    for axis in axes:
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right", fontsize=8, ncol=2)
    return save_figure(fig, target, title)

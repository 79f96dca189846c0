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


def _save(fig, target: str | os.PathLike, title: str) -> Path:
    # Title, layout, then the PNG written atomically; the figure is closed either way.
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
    return _save(fig, target, title)


def plot_free_response(
    t: np.ndarray,
    angles: dict[str, np.ndarray],
    target,
    *,
    measured: tuple[np.ndarray, dict[str, np.ndarray]] | None = None,
    fitted: tuple[np.ndarray, dict[str, np.ndarray]] | None = None,
    title: str,
) -> Path:
    """θ1 and θ2 of a free response (and a fitted model's and a measured one), to
    ``target`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=FIGURE_SIZE, dpi=DPI, sharex=True)
    for axis, name in zip(axes, ("theta1", "theta2"), strict=True):
        axis.plot(t, angles[name], label=f"{name}, MuJoCo" + (", nominal" if fitted else ""))
        if fitted is not None:
            axis.plot(fitted[0], fitted[1][name], label=f"{name}, MuJoCo, fitted")
        if measured is not None:
            axis.plot(measured[0], measured[1][name], "--", label=f"{name}, measured")
        axis.set_ylabel(f"{name} (rad)")
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right")
    axes[-1].set_xlabel("time (s)")
    return _save(fig, target, title)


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
    return _save(fig, target, title)


def plot_study(summary: dict, target: str | os.PathLike, *, estimates=None) -> Path:
    """One PNG a person can read at a glance: the region-of-attraction map (with the
    design's linear estimate drawn over it), the robustness curves per factor, or the
    success-against-size curve of the trials with its 95 % band."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    study = summary["study"]
    head = f"{summary['system']} / {summary['design']}: {study}"
    if study == "roa":
        fig, axis = plt.subplots(figsize=(7.0, 6.0), dpi=DPI)
        names = list(summary["map"]["axes"])
        a, b = (np.array(summary["map"]["axes"][n]) for n in names)
        success = np.array(summary["map"]["success"])
        da, db = (a[1] - a[0]) / 2, (b[1] - b[0]) / 2
        axis.imshow(
            success,
            origin="lower",
            extent=(a[0] - da, a[-1] + da, b[0] - db, b[-1] + db),
            aspect="auto",
            cmap=matplotlib.colors.ListedColormap(["#d9534f", "#5cb85c"]),
            vmin=0,
            vmax=1,
        )
        fa, fb = np.meshgrid(np.linspace(a[0], a[-1], 401), np.linspace(b[0], b[-1], 401))
        for (label, estimate), style in zip((estimates or {}).items(), ("-", "--"), strict=False):
            if estimate is not None:
                axis.contour(
                    fa,
                    fb,
                    estimate(fa, fb),
                    levels=[1.0],
                    colors="k",
                    linestyles=style,
                    linewidths=1.5,
                )
                axis.plot([], [], "k", ls=style, label=label)
        if any(e is not None for e in (estimates or {}).values()):
            axis.legend(loc="upper right", fontsize=8)
        axis.set_xlabel(f"{names[0]} − target (rad{'/s' if names[0].endswith('_dot') else ''})")
        axis.set_ylabel(f"{names[1]} − target (rad{'/s' if names[1].endswith('_dot') else ''})")
        title = f"{head}: {summary['success_fraction']:.0%} of the starts caught (green)"
    elif study == "robustness":
        factors = summary["factors"]
        columns = 4
        rows = -(-len(factors) // columns)
        fig, axes = plt.subplots(rows, columns, figsize=(12.0, 2.4 * rows), dpi=DPI, squeeze=False)
        for axis, (name, data) in zip(axes.flat, factors.items(), strict=False):
            axis.plot(data["values"], data["success_fraction"], "o-", ms=3)
            axis.set_ylim(-0.05, 1.05)
            axis.set_title(name, fontsize=9)
            axis.set_xlabel(data["unit"], fontsize=8)
            axis.grid(True, alpha=0.3)
        for axis in list(axes.flat)[len(factors) :]:
            axis.set_visible(False)
        title = f"{head}: score {summary['score']:.3f} (the mean success)"
    elif study == "perturbed":
        factors = summary["runs_by_factor"]
        fig, axis = plt.subplots(figsize=(8.0, 0.45 * len(factors) + 2.0), dpi=DPI)
        for row, data in enumerate(factors.values()):
            scales, won = np.array(data["scales"]), np.array(data["success"], dtype=bool)
            spread = 0.12 * np.sin(np.arange(len(scales)) * 2.4)  # a fixed jitter per run
            axis.plot(scales[won], row + spread[won], "o", ms=3, color="#5cb85c")
            axis.plot(scales[~won], row + spread[~won], "x", ms=5, color="#d9534f")
        axis.plot([], [], "o", color="#5cb85c", label="caught and held")
        axis.plot([], [], "x", color="#d9534f", label="failed")
        axis.set_yticks(range(len(factors)), list(factors))
        axis.set_xlabel("scale on the documented value (every factor drawn at once)")
        axis.legend(loc="upper right", fontsize=8)
        axis.grid(True, alpha=0.3)
        low, high = summary["ci95"]
        title = (
            f"{head}: {summary['success_fraction']:.0%} succeed (95 % {low:.0%}–{high:.0%}); "
            f"{summary['perturbation']}"
        )
    else:
        fig, axis = plt.subplots(figsize=(7.0, 4.5), dpi=DPI)
        curve = summary["curve"]
        size = [c["size"] for c in curve]
        fraction = [c["success_fraction"] for c in curve]
        axis.fill_between(
            size,
            [c["ci95"][0] for c in curve],
            [c["ci95"][1] for c in curve],
            alpha=0.25,
            label="95 % interval",
        )
        axis.plot(size, fraction, "o-", label="success fraction")
        axis.axhline(0.7, color="k", ls=":", lw=1, label="70 %")
        if summary["size_at_70_percent"] is not None:
            axis.axvline(summary["size_at_70_percent"], color="k", ls="--", lw=1)
        axis.set_xlabel(
            "perturbation size (uniform in ± size on " + ", ".join(summary["curve_states"]) + ")"
        )
        axis.set_ylabel("success fraction")
        axis.set_ylim(-0.05, 1.05)
        axis.grid(True, alpha=0.3)
        axis.legend(loc="lower left", fontsize=8)
        title = head + ": success against perturbation size"
    return _save(fig, target, title)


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
    return _save(fig, target, title)

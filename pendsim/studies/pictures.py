"""A study written out: ``runs.csv`` (one row per run: what it varied, its outcome),
``summary.json`` and ``study.png`` (the map with its linear estimates, the robustness curves,
the perturbed runs by factor, or the success curve with its 95 % band), each atomically."""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from pendsim.files import write_text
from pendsim.plots import DPI, save_figure
from pendsim.studies.run import StudyResult
from pendsim.studies.statistics import linear_estimate, summarize


def write_study(result: StudyResult, directory) -> dict[str, Any]:
    """Write ``runs.csv`` (one row per run: what it varied, its outcome), ``summary.json`` and
    ``study.png`` into ``directory``, each atomically; returns the summary and the paths."""
    directory = Path(directory)
    summary = summarize(result)
    keys = list(dict(result.plan.runs[0].label)) if result.plan.runs else []
    outcome_keys = list(result.outcomes[0]) if result.outcomes else []
    table = io.StringIO()
    writer = csv.writer(table, lineterminator="\n")
    writer.writerow(["run", *keys, *outcome_keys])
    for index, (run, outcome) in enumerate(zip(result.plan.runs, result.outcomes, strict=True)):
        label = dict(run.label)
        writer.writerow([index, *(label[k] for k in keys), *(outcome[k] for k in outcome_keys)])
    paths = {
        "csv": write_text(directory / "runs.csv", table.getvalue()),
        "json": write_text(directory / "summary.json", json.dumps(summary, indent=1) + "\n"),
    }
    estimates = {}
    if result.plan.study == "roa":
        estimates = {
            "linear estimate, the law as it runs": linear_estimate(result.plan),
            "linear estimate, state feedback alone": linear_estimate(result.plan, observer=False),
        }
    paths["png"] = plot_study(summary, directory / "study.png", estimates=estimates)
    return {"summary": summary, **paths}


def plot_study(summary: dict, target: str | os.PathLike, *, estimates=None) -> Path:
    """One PNG a person can read at a glance: the region-of-attraction map (with the
    design's linear estimate drawn over it), the robustness curves per factor, or the
    success-against-size curve of the trials with its 95 % band."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    study = summary["study"]
    head = f"{summary['rig']} / {summary['design']}: {study}"
    if study == "global":
        fig, axis = plt.subplots(figsize=(7.0, 4.0), dpi=DPI)
        uptimes = summary["uptimes"]
        axis.bar(range(len(uptimes)), uptimes, color="#5b8cc0")
        axis.axhline(summary["uptime"], color="k", ls="--", lw=1, label="mean")
        axis.set_xlabel("run")
        axis.set_ylabel(f"share of the run with the tip above {summary['height_threshold']:.3g} m")
        axis.set_ylim(0, 1.05)
        axis.legend(loc="upper right", fontsize=8)
        axis.grid(True, axis="y", alpha=0.3)
        title = f"{head}: uptime {summary['uptime']:.3f} (ICRA 2025 global-policy test)"
    elif study == "realaigym":
        fig, axis = plt.subplots(figsize=(10.0, 4.8), dpi=DPI)
        names = list(summary["categories"])
        entries = [(f"pendsim {summary['design']}", list(summary["categories"].values()))]
        for name, entry in summary["leaderboard"]["entries"].items():
            if entry["categories"] is not None:  # only those whose six categories are known
                entries.append((f"leaderboard: {name}", list(entry["categories"])))
        width = 0.8 / len(entries)
        place = np.arange(len(names))
        for i, (label, values) in enumerate(entries):
            axis.bar(place + (i - (len(entries) - 1) / 2) * width, values, width, label=label)
        axis.set_xticks(place, [n.replace("_", " ") for n in names])
        axis.set_ylim(0, 1.05)
        axis.set_ylabel("fraction of levels passed")
        axis.grid(True, axis="y", alpha=0.3)
        axis.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=len(entries), fontsize=8)
        board = ", ".join(
            f"{n} {e['overall']:.3f}" for n, e in summary["leaderboard"]["entries"].items()
        )
        title = (
            f"{head}: robustness {summary['score']:.3f}, performance "
            f"{summary['performance']['score']:.3f}; leaderboard (theirs): {board}"
        )
    elif study == "roa":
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
    return save_figure(fig, target, title)


__all__ = ["plot_study", "write_study"]

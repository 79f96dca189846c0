"""The thesis's free-response check: simulate the release from θ1 = 30°, θ2 = 0 and compare
oscillation periods crest to crest with a recording of the real rig."""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks

from pendsim import scenarios, systems
from pendsim.errors import InputError
from pendsim.files import read_table

PERIOD_WINDOW = 3.0  # s: the thesis compares the first seconds, before Coulomb friction shows
# A crest must stand out by this fraction of the signal's range (quantised recordings have
# flat tops and single-count wiggles that are not crests).
CREST_PROMINENCE = 0.05
# Each crest's time is the vertex of a parabola fitted to the samples this close to it: 0.3°
# counts leave a free response's crest flat for ~±30 ms, and a sample's noise would pick any
# point of that plateau; ±50 ms of a 0.5–1 s swing is still parabolic to a few per cent.
CREST_FIT = 0.05  # s


@dataclass(frozen=True)
class Crests:
    """Crest times (s) of one angle and the periods between consecutive crests (s)."""

    times: np.ndarray
    periods: np.ndarray


def crests(t: np.ndarray, angle: np.ndarray, *, window: float = PERIOD_WINDOW) -> Crests:
    """Crests of ``angle`` within the first ``window`` seconds, and their spacing.

    A crest is a peak standing out by :data:`CREST_PROMINENCE` of the signal's range, at
    least twice :data:`CREST_FIT` from the next higher one; its
    time is the vertex of a least-squares parabola through the samples within
    :data:`CREST_FIT` of it (so flat, quantised tops and noise do not move it by samples).
    """
    keep = t <= t[0] + window
    times, signal = np.asarray(t, dtype=float)[keep], np.asarray(angle, dtype=float)[keep]
    span = float(np.ptp(signal)) if signal.size else 0.0
    # two peaks of one noisy top within the parabola's reach are one crest
    step = float(np.median(np.diff(times))) if times.size > 1 else 1.0
    peaks, _ = find_peaks(
        signal,
        prominence=CREST_PROMINENCE * span if span > 0 else None,
        distance=max(1, round(2 * CREST_FIT / step)),
    )
    refined = []
    for peak in peaks:
        near = np.abs(times - times[peak]) <= CREST_FIT
        if np.count_nonzero(near) < 3:
            refined.append(times[peak])
            continue
        a, b, _ = np.polyfit(times[near] - times[peak], signal[near], 2)
        vertex = -b / (2 * a) if a < 0 else 0.0
        refined.append(times[peak] + float(np.clip(vertex, -CREST_FIT, CREST_FIT)))
    found = np.array(refined)
    return Crests(times=found, periods=np.diff(found))


def simulated_free_response(params=None, *, duration: float = 15.0):
    """``(t, {"theta1": …, "theta2": …})``: MuJoCo's free response, absolute angles (rad)."""
    result = scenarios.run_scenario(
        "unam_double_pendulum", "free_response", duration=duration, plant_params=params
    )
    report_map = systems.unam_double_pendulum.RIG.report_map
    report = result.trajectory.states @ report_map.matrix.T
    names = report_map.state_names
    t = result.trajectory["time"]
    return t, {
        "theta1": report[:, names.index("theta1")],
        "theta2": report[:, names.index("theta2")],
    }


def read_measured(path: str | os.PathLike, *, name: str = "measured"):
    """A recording as CSV with a header: ``time`` and either ``theta1, theta2`` (absolute, rad,
    the thesis's) or ``shoulder, elbow`` (the encoders': elbow relative; also as
    ``shoulder_encoder, elbow_encoder``, the columns of ``pendsim identify``'s recordings).
    Lines starting with ``#`` are comments; other columns (such as ``u``) are ignored.

    Raises:
        InputError: naming the argument ``name``, when the file cannot be read, a row is not
            all numbers (naming the row: :func:`pendsim.files.read_table`), or it lacks those
            columns.
    """
    table = read_table(path, name=name)
    header = table.header
    data = np.array(table.values, dtype=float).reshape(-1, len(header))
    if "time" not in header:
        raise InputError(
            f"{name} {str(path)!r} needs a header with time and theta1, theta2 "
            f"(or shoulder, elbow); found {', '.join(header)}"
        )
    column = {name: data[:, i] for i, name in enumerate(header)}
    for encoder in ("shoulder", "elbow"):
        if f"{encoder}_encoder" in column:
            column.setdefault(encoder, column[f"{encoder}_encoder"])
    if {"theta1", "theta2"} <= column.keys():
        angles = {"theta1": column["theta1"], "theta2": column["theta2"]}
    elif {"shoulder", "elbow"} <= column.keys():
        angles = {"theta1": column["shoulder"], "theta2": column["shoulder"] + column["elbow"]}
    else:
        raise InputError(
            f"{name} {str(path)!r} needs theta1, theta2 or shoulder, elbow "
            f"columns; found {', '.join(header)}"
        )
    return column["time"], angles

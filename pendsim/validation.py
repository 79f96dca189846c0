"""The free-response check (``pendsim validate``): a rig released at rest as it declares
(``RIG.free_response``: the UNAM thesis's release of link 1 from 30°; a cart rig's pendulums
swinging with the cart held), its oscillation periods compared crest to crest with a recording
of the real rig."""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks

from controllers.openloop import OpenLoop
from pendsim import rigs
from pendsim.declarations import FreeResponse, Sensing
from pendsim.errors import InputError
from pendsim.files import read_table
from pendsim.params import RigParams
from pendsim.rig import Rig

# A held joint is pinned by an equality constraint this stiff (s, damping ratio): 2 ms, the
# shortest MuJoCo keeps stable at its 1 ms step; a pendulum's pull on a held cart then moves
# it by ~10 µm.
HOLD_SOLREF = (0.002, 1.0)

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


def free_response(rig: Rig) -> FreeResponse:
    """The rig's declared free response; ``InputError`` naming the rigs that have one."""
    if rig.free_response is None:
        having = ", ".join(n for n, r in rigs.RIGS.items() if r.free_response is not None)
        raise InputError(f"{rig.name} declares no free response; validate runs on: {having}")
    return rig.free_response


def simulated_free_response(
    rig: str | Rig, params: RigParams | None = None, *, duration: float | None = None
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """``(t, {angle: …})``: MuJoCo's free response of the rig (released at rest as it
    declares, no input, its held joints pinned where they start), the report's absolute
    angles it compares (rad) at every control sample."""
    import mujoco

    from pendsim.simulate import simulate

    rig = rigs.get(rig)
    spec = free_response(rig)
    duration = spec.duration if duration is None else duration
    x0 = rig.from_report(spec.start)
    built = rig.build_spec(params)
    for joint in spec.held:
        pin = built.add_equality()
        pin.type = mujoco.mjtEq.mjEQ_JOINT
        pin.objtype = mujoco.mjtObj.mjOBJ_JOINT
        pin.name1 = joint
        data = np.zeros(len(pin.data))
        data[0] = x0[rig.joint_names.index(rig.joint(joint).name)]  # q = c0: where it starts
        pin.data = data
        pin.solref = HOLD_SOLREF
    law = OpenLoop(dt=rig.control_period, signals=rig.signals)
    run = simulate(built.compile(), law, x0, duration=duration, sensing=Sensing(quantize=False))
    report = run.states @ rig.report_map.matrix.T
    names = rig.report_map.state_names
    return run["time"], {a: report[:, names.index(a)] for a in spec.angles}


def read_measured(
    rig: str | Rig, path: str | os.PathLike, *, name: str = "measured"
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """A recording of the free response as CSV with a header: ``time`` and either the report's
    absolute angles the rig compares (the UNAM rig: ``theta1, theta2``) or every pendulum
    encoder (``<joint>`` or ``<joint>_encoder``, the columns of ``pendsim identify``'s
    recordings; relative angles are made absolute). Lines starting with ``#`` are comments;
    other columns (such as ``u``) are ignored.

    Raises:
        InputError: naming the argument ``name``, when the file cannot be read, a row is not
            all numbers (naming the row: :func:`pendsim.files.read_table`), or it lacks those
            columns.
    """
    rig = rigs.get(rig)
    spec = free_response(rig)
    table = read_table(path, name=name)
    header = table.header
    data = np.array(table.values, dtype=float).reshape(-1, len(header))
    joints = [j.name for j in rig.pendulum_joints]
    wanted = (
        f"time and {', '.join(spec.angles)} (or the encoders "
        f"{', '.join(joints)}); found {', '.join(header)}"
    )
    if "time" not in header:
        raise InputError(f"{name} {str(path)!r} needs a header with {wanted}")
    column = {h: data[:, i] for i, h in enumerate(header)}
    for joint in rig.joints:
        if joint.sensor in column:
            column.setdefault(joint.name, column[joint.sensor])
    if set(spec.angles) <= column.keys():
        return column["time"], {a: column[a] for a in spec.angles}
    if set(joints) <= column.keys():
        qpos = np.zeros((len(data), len(rig.joints)))
        for i, joint in enumerate(rig.joints):
            if joint.kind == "hinge":
                qpos[:, i] = column[joint.name]
        absolute = rig.absolute_angles(qpos)  # (N, hinges), in the hinges' order
        by_joint = {j.name: absolute[:, k] for k, j in enumerate(rig.pendulum_joints)}
        return column["time"], {a: by_joint[_hinge_of(rig, a)] for a in spec.angles}
    raise InputError(f"{name} {str(path)!r} needs {wanted}")


def _hinge_of(rig: Rig, angle: str) -> str:
    # the hinge whose absolute angle is the report state ``angle``
    return next(j.name for j in rig.pendulum_joints if rig.report_angle(j.name) == angle)

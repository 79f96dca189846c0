"""A rig's designed law as C for its microcontroller, or as JSON (``pendsim export``); the
compiled C run back in the simulator (software in the loop), and its time per call.

The C is :func:`controllers.export.c_source`'s (``--form float32``: float32, no
dependencies) or :func:`controllers.fixed_c.c_fixed_source`'s (``--form fixed``: integers
only, for a processor without floating point), ``pendsim_<rig>_<design>.h/.c`` either way.
The fixed form is scaled from the signals' ranges in :func:`recording`, a closed loop of the
Python law: :data:`RANGE_MARGIN` times each signal's largest deviation there. Compiling
needs a C compiler (``cc``) only for :func:`compile_library` and :func:`time_step`; writing
the files needs nothing.
"""

from __future__ import annotations

import ctypes
import functools
import json
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from controllers.affine import AffineSample
from controllers.export import (
    NotExportable,
    affine_step,
    c_source,
    exportable,
    json_description,
    state_lines,
)
from controllers.fixed import FixedStep, fixed_step
from controllers.fixed_c import c_fixed_source
from controllers.laws import Law, Opaque, Signals, Step
from pendsim import rigs
from pendsim.designs import runnable_law
from pendsim.errors import InputError
from pendsim.files import write_text
from pendsim.params import RigParams
from pendsim.rig import Rig
from pendsim.runs import Trajectory
from pendsim.simulate import simulate

LANGUAGES = ("c", "json")
FORMS = ("float32", "fixed")
RECORD_OFFSET = 0.1  # rad on the first pendulum joint: a start every balance design catches
RECORD_SECONDS = 2.0
RANGE_MARGIN = 4.0  # a signal's range: this many times its largest deviation in the record
MIN_COUNTS = 256  # and at least this many counts of a reading
ENVELOPE_SECONDS = 4.0  # the longest run of a scenario the ranges are taken from


def prefix(rig: Rig, design: str) -> str:
    """The C identifier prefix and file stem: ``pendsim_<rig>_<design>``."""
    return f"pendsim_{rig.name}_{design}"


def describe(rig: Rig, design: str, law: Law) -> str:
    """The header comment: what the law is, its period, units and the orders of its arrays."""
    linear = exportable(law)
    units = {j.sensor: j.unit for j in rig.joints}
    lines = [
        f"{rig.name} / {design}: {rig.title}",
        f"Sample period {law.dt:g} s; call step once per period, hold its output until the next.",
        "Readings y, in this order (absolute, as the encoders count from the rig's zero):",
        *(f"  y[{i}] = {s} ({units.get(s, '')})" for i, s in enumerate(law.signals.outputs)),
        f"Output: {law.signals.inputs[0]} in {rig.input_unit}, saturated at "
        f"±{linear.u_max:g} {rig.input_unit}.",
    ]
    return "\n".join([*lines, *state_lines(linear)])


def check_exportable(
    rig: Rig,
    design: str,
    params: RigParams | None = None,
    *,
    form: str = "float32",
    argument: str = "form",
) -> None:
    """``InputError`` (one line) unless ``design`` is runnable and its law exports in
    ``form`` (named ``argument`` in the message)."""
    law = runnable_law(rig, design, params)
    exportable(law)
    check_form(form, law, argument=argument)


def check_form(form: str, law: Law, *, argument: str = "form") -> None:
    """``InputError`` unless ``form`` is one of :data:`FORMS` and ``law`` has it (the fixed
    form is an observer-feedback law's); ``argument`` names it in the message."""
    if form not in FORMS:
        raise InputError(f"{argument} must be one of: {', '.join(FORMS)}; got {form!r}")
    if form == "fixed" and not isinstance(exportable(law).sample(), AffineSample):
        raise NotExportable(
            f"the fixed form is written for observer feedback; a {type(law).__name__} "
            "exports as float32 only"
        )


@dataclass(frozen=True)
class Recording:
    """A closed loop of a design's Python law on its MuJoCo rig, from the operating point with
    :data:`RECORD_OFFSET` on the first pendulum joint, for :data:`RECORD_SECONDS`: the
    readings and references it was given, and its states (one more than samples)."""

    run: Trajectory
    readings: np.ndarray  # (N, p)
    references: np.ndarray  # (N,)
    states: np.ndarray  # (N + 1, nz)


def recording(rig: Rig, design: str, params: RigParams | None = None) -> Recording:
    """The :class:`Recording` of ``design`` from :func:`start` (its law stepped again on the
    run's readings gives its states); kept for the process (its arrays are read, never
    written)."""
    law = runnable_law(rig, design, params)
    return _record(rig, design, params, tuple(start(rig, law)), RECORD_SECONDS)


def envelope(rig: Rig, design: str, params: RigParams | None = None) -> list[Recording]:
    """What the fixed form's ranges are taken from: the :func:`recording`, and ``design``'s
    law run from the start of every scenario of the rig that balances about the same
    operating point (its documented experiments: a cart off centre, a pendulum moving), each
    for at most :data:`ENVELOPE_SECONDS`."""
    law = runnable_law(rig, design, params)
    x_op = np.asarray(exportable(law).linear_controller().y_op)
    runs = [recording(rig, design, params)]
    for scenario in rig.scenarios:
        if scenario.design is None or not scenario.feedback:
            continue
        other = runnable_law(rig, scenario.design, params).linear()
        if other is None or not np.allclose(other.linear_controller().y_op, x_op):
            continue
        seconds = min(scenario.duration, ENVELOPE_SECONDS)
        x0 = tuple(float(v) for v in rig.from_report(scenario.start))
        runs.append(_record(rig, design, params, x0, seconds))
    return runs


@functools.lru_cache(maxsize=64)
def _record(
    rig: Rig, design: str, params: RigParams | None, x0: tuple[float, ...], seconds: float
) -> Recording:
    law = runnable_law(rig, design, params)
    run = simulate(rig.build_model(params), law, np.array(x0), duration=seconds)
    readings = np.column_stack([run[s] for s in law.signals.outputs])
    references = np.asarray(run["r"], dtype=float)
    states = [np.asarray(law.initial_state(), dtype=float)]
    for y, r in zip(readings, references, strict=True):
        states.append(np.asarray(law.step(states[-1], y, float(r)).state, dtype=float))
    return Recording(run, readings, references, np.array(states))


def start(rig: Rig, law: Law) -> np.ndarray:
    """The law's operating point (its design model's, else the rig's equilibrium) with
    :data:`RECORD_OFFSET` added on the first pendulum joint."""
    plant = exportable(law).design_model()
    x0 = rig.equilibrium_state() if plant is None else np.asarray(plant.x_op, dtype=float)
    x0 = np.array(x0, dtype=float)
    x0[rig.joint_names.index(rig.pendulum_joints[0].name)] += RECORD_OFFSET
    return x0


def fixed_form(rig: Rig, design: str, params: RigParams | None = None) -> FixedStep:
    """``design``'s law in fixed point (:mod:`controllers.fixed`), each signal's range
    :data:`RANGE_MARGIN` times its largest deviation in the :func:`envelope` (a reading's at
    least :data:`MIN_COUNTS` counts), the reference's ±1 in its unit."""
    law = runnable_law(rig, design, params)
    check_form("fixed", law)
    linear = exportable(law)
    sample = linear.sample()
    assert isinstance(sample, AffineSample)  # check_form said so
    step = affine_step(sample, linear.linear_controller().y_op)
    runs = envelope(rig, design, params)
    readings = np.vstack([run.readings for run in runs])
    before = np.vstack([run.states[:-1] for run in runs])  # the state each reading meets
    steps = rig.encoder_resolutions(params)
    reading_step = np.array([steps[s] for s in law.signals.outputs])
    deviation = np.max(np.abs(readings - step.y_op), axis=0)
    reading_range = np.maximum(RANGE_MARGIN * deviation, MIN_COUNTS * reading_step)
    state_range = RANGE_MARGIN * np.max(np.abs(np.vstack([r.states for r in runs])), axis=0)
    if not (np.all(reading_range > 0) and np.all(state_range > 0)):
        raise NotExportable(f"{design}: a signal that never moves in the record has no range")
    measures = _measured_states(linear)
    innovation_range = np.zeros(len(measures))
    for m, j in enumerate(measures):
        if j >= 0:
            gap = readings[:, m] - step.y_op[m] - before[:, j]
            innovation_range[m] = max(RANGE_MARGIN * np.max(np.abs(gap)),
                                      MIN_COUNTS * reading_step[m])  # fmt: skip
    return fixed_step(
        step,
        reading_step=reading_step,
        reading_range=reading_range,
        state_range=state_range,
        measures=measures,
        innovation_range=innovation_range,
    )


def _measured_states(linear) -> np.ndarray:
    # the state each reading reads (its row of the design model's C is within 1 % of a unit
    # vector: MuJoCo's sensors, read before the step integrates, add terms of order dt), −1
    # where none does; the rewrite is exact whatever C is, this only picks where it helps
    plant = linear.design_model()
    rows = np.zeros((len(linear.signals.outputs), 0)) if plant is None else np.asarray(plant.C)
    measures = np.full(rows.shape[0], -1)
    for m, row in enumerate(rows):
        if not row.size:
            continue
        j = int(np.argmax(np.abs(row)))
        if abs(row[j] - 1) < 0.01 and np.sum(np.abs(np.delete(row, j))) < 0.01:
            measures[m] = j
    return measures


def fixed_lines(rig: Rig, fixed: FixedStep, law: Law) -> list[str]:
    """What the fixed form's integers mean, as lines of its header comment."""
    units = {j.sensor: j.unit for j in rig.joints}
    lines = ["Integers (each value = integer × its scale):"]
    for i, sensor in enumerate(law.signals.outputs):
        lines.append(
            f"  count[{i}] = {sensor}: {fixed.reading_scale[i]:.9g} {units.get(sensor, '')} "
            f"per count; the law takes count − {int(fixed.reading_op[i])}, saturated at "
            f"±{int(fixed.reading_limit[i])}"
        )
    lines.append(f"  r: {fixed.reference_scale:.9g} per unit of the int16")
    lines.append(f"  u_q: {fixed.input_scale:.9g} {rig.input_unit} per unit (±32767: the limit)")
    scales = ", ".join(f"{v:.6g}" for v in fixed.state_scale / 2**16)
    lines.append(f"  z[i]: the state's deviation, per unit: {scales}")
    return lines


def export(
    rig: str | Rig,
    design: str,
    lang: str,
    directory: str | Path,
    *,
    form: str = "float32",
    params: RigParams | None = None,
) -> list[Path]:
    """Write ``design``'s law as ``lang`` (``c``: ``.h`` and ``.c``; ``json``) in ``form``
    (``float32``; ``fixed``: C only) into ``directory``, each file atomically; returns the
    paths."""
    if lang not in LANGUAGES:
        raise InputError(f"lang must be one of: {', '.join(LANGUAGES)}; got {lang!r}")
    rig = rigs.get(rig)
    check_exportable(rig, design, params, form=form)
    if form == "fixed" and lang != "c":
        raise InputError(f"form fixed is written as C only; got lang {lang!r}")
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    return [
        write_text(directory / file, text)
        for file, text in sources(rig, design, lang, form=form, params=params).items()
    ]


def sources(
    rig: Rig, design: str, lang: str, *, form: str = "float32", params: RigParams | None = None
) -> dict[str, str]:
    """What :func:`export` writes: file name → text."""
    law = runnable_law(rig, design, params)
    name = prefix(rig, design)
    if form == "fixed":
        fixed = fixed_form(rig, design, params)
        comment = "\n".join([describe(rig, design, law), *fixed_lines(rig, fixed, law)])
        header, source = c_fixed_source(fixed, name=name, comment=comment, dt=law.dt)
        return {f"{name}.h": header, f"{name}.c": source}
    if lang == "json":
        payload = {"rig": rig.name, "design": design, **json_description(law)}
        payload["input_unit"] = rig.input_unit
        return {f"{name}.json": json.dumps(payload, indent=1) + "\n"}
    header, source = c_source(law, name=name, comment=describe(rig, design, law))
    return {f"{name}.h": header, f"{name}.c": source}


def compiler() -> str:
    """The C compiler on PATH (``cc``); ``InputError`` if there is none."""
    found = shutil.which("cc")
    if found is None:
        raise InputError("no C compiler: cc is not on PATH")
    return found


def compile_library(source: Path, directory: Path) -> Path:
    """``source`` (a generated ``.c``) built as a shared library in ``directory``, with
    warnings as errors."""
    library = directory / f"lib{source.stem}.so"
    command = [compiler(), "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic"]
    command += ["-shared", "-fPIC", "-o", str(library), str(source)]
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"cc failed on {source.name}: {done.stderr.strip()}")
    return library


@dataclass(frozen=True, kw_only=True)
class CompiledLaw(Opaque):
    """The compiled C of a law, as a law the simulator runs (one run at a time): the state is
    the C struct's bytes, the readings are rounded to float32 as the C receives them."""

    library: ctypes.CDLL
    name: str
    dt: float
    signals: Signals
    n_state: int

    @classmethod
    def load(cls, library: Path, name: str, law) -> CompiledLaw:
        """The library built from ``name``'s source, for ``law`` (its period and signals)."""
        lib = ctypes.CDLL(str(library))
        n_state = len(np.asarray(law.initial_state()))  # what the C struct holds
        getattr(lib, f"{name}_step").restype = ctypes.c_float
        getattr(lib, f"{name}_step").argtypes = [
            ctypes.c_void_p,
            ctypes.POINTER(ctypes.c_float),
            ctypes.c_float,
        ]
        getattr(lib, f"{name}_init").argtypes = [ctypes.c_void_p]
        signals = law.signals.without_estimates()
        return cls(library=lib, name=name, dt=law.dt, signals=signals, n_state=n_state)

    def initial_state(self, batch: int | None = None) -> np.ndarray:
        """What ``init`` writes."""
        if batch is not None:
            raise InputError("the compiled law runs one run at a time")
        state = np.zeros(self.n_state, dtype=np.float32)
        getattr(self.library, f"{self.name}_init")(state.ctypes.data)
        return state

    def step(self, state: np.ndarray, y, r: float = 0.0) -> Step:
        """One call of the C step."""
        state = np.array(state, dtype=np.float32, copy=True)
        readings = np.ascontiguousarray(np.asarray(y, dtype=np.float32))
        pointer = readings.ctypes.data_as(ctypes.POINTER(ctypes.c_float))
        u = getattr(self.library, f"{self.name}_step")(state.ctypes.data, pointer, float(r))
        return Step(state, np.array([float(u)]), np.zeros(0))


TIMING_MAIN = """#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "{name}.h"

int main(void)
{{
    {name}_state s;
    float y[{p}];
    volatile float sink = 0.0f;
    struct timespec t0, t1;
    long i, n = {calls};
    int j;
    {name}_init(&s);
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (i = 0; i < n; ++i) {{
        for (j = 0; j < {p}; ++j) {{
            y[j] = {y_op}[j] + 1e-3f * (float)((i + j) % 7 - 3);
        }}
        sink += {name}_step(&s, y, 0.0f);
    }}
    clock_gettime(CLOCK_MONOTONIC, &t1);
    printf("%.3f\\n", ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / n);
    return sink == 12345.0f;
}}
"""


def time_step(rig: str | Rig, design: str, *, calls: int = 1_000_000) -> float:
    """Nanoseconds per call of the exported C step on this machine (built with ``-O2``,
    readings moving by a few milliradians about the operating point)."""
    rig = rigs.get(rig)
    law = runnable_law(rig, design)
    name = prefix(rig, design)
    with tempfile.TemporaryDirectory(prefix="pendsim-time-") as scratch:
        folder = Path(scratch)
        export(rig, design, "c", folder)
        y_op = _operating_readings(law)
        values = "{" + ", ".join(f"{v:.9e}f" for v in y_op) + "}"
        main = TIMING_MAIN.format(
            name=name, p=len(y_op), calls=int(calls), y_op=f"((const float[]){values})"
        )
        (folder / "main.c").write_text(main, encoding="utf-8")
        binary = folder / "timing"
        command = [compiler(), "-std=c99", "-O2", "-o", str(binary)]
        command += [str(folder / "main.c"), str(folder / f"{name}.c"), f"-I{folder}"]
        done = subprocess.run(command, capture_output=True, text=True, check=False)
        if done.returncode != 0:
            raise RuntimeError(f"cc failed on the timing harness: {done.stderr.strip()}")
        run = subprocess.run([str(binary)], capture_output=True, text=True, check=False)
        return float(run.stdout.strip())


def _operating_readings(law: Law) -> np.ndarray:
    return np.asarray(exportable(law).linear_controller().y_op, dtype=float)


__all__ = [
    "FORMS",
    "LANGUAGES",
    "CompiledLaw",
    "Recording",
    "check_form",
    "compile_library",
    "export",
    "fixed_form",
    "prefix",
    "recording",
    "sources",
    "time_step",
]

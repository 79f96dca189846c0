"""A rig's designed law as C for its microcontroller, or as JSON (``pendsim export``); the
compiled C run back in the simulator (software in the loop), and its time per call.

The C is :func:`controllers.export.c_source`'s: ``pendsim_<rig>_<design>.h/.c``, float32,
no dependencies. Compiling needs a C compiler (``cc``) only for :func:`compile_library` and
:func:`time_step`; writing the files needs nothing.
"""

from __future__ import annotations

import ctypes
import json
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from controllers.export import c_source, exportable, json_description, state_lines
from controllers.laws import Law, Signals, Step
from pendsim import rigs
from pendsim.designs import runnable_law
from pendsim.errors import InputError
from pendsim.files import write_text
from pendsim.params import RigParams
from pendsim.rig import Rig

LANGUAGES = ("c", "json")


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


def check_exportable(rig: Rig, design: str, params: RigParams | None = None) -> None:
    """``InputError`` (one line) unless ``design`` is runnable and its law exports."""
    exportable(runnable_law(rig, design, params))


def export(
    rig: str | Rig,
    design: str,
    lang: str,
    directory: str | Path,
    *,
    params: RigParams | None = None,
) -> list[Path]:
    """Write ``design``'s law as ``lang`` (``c``: ``.h`` and ``.c``; ``json``) into
    ``directory``, each file atomically; returns the paths."""
    if lang not in LANGUAGES:
        raise InputError(f"lang must be one of: {', '.join(LANGUAGES)}; got {lang!r}")
    rig = rigs.get(rig)
    law = runnable_law(rig, design, params)
    name = prefix(rig, design)
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    if lang == "json":
        payload = {"rig": rig.name, "design": design, **json_description(law)}
        payload["input_unit"] = rig.input_unit
        return [write_text(directory / f"{name}.json", json.dumps(payload, indent=1) + "\n")]
    header, source = c_source(law, name=name, comment=describe(rig, design, law))
    return [
        write_text(directory / f"{name}.h", header),
        write_text(directory / f"{name}.c", source),
    ]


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
class CompiledLaw:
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
        signals = Signals(outputs=law.signals.outputs, inputs=law.signals.inputs)
        return cls(library=lib, name=name, dt=law.dt, signals=signals, n_state=n_state)

    def initial_state(self, batch: int | None = None) -> np.ndarray:
        """What ``init`` writes."""
        if batch is not None:
            raise InputError("the compiled law runs one run at a time")
        state = np.zeros(self.n_state, dtype=np.float32)
        getattr(self.library, f"{self.name}_init")(state.ctypes.data)
        return state

    def prediction(self, state: np.ndarray) -> np.ndarray:
        """Nothing is reported: shape ``(0,)``."""
        return np.zeros(0)

    def seeded_state(self, estimate: np.ndarray) -> np.ndarray:
        """A fresh state."""
        return self.initial_state()

    def linear(self) -> None:
        """Compiled code is not described as a linear system here."""
        return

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


__all__ = ["LANGUAGES", "CompiledLaw", "compile_library", "export", "prefix", "time_step"]

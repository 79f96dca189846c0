"""The cart-pole rig's firmware (``firmware/cartpole/``, ``pendsim firmware``): built around a
design's exported fixed-point law for the Arduino Mega 2560, and run in simavr with the MuJoCo
rig on its pins (:func:`run_bench`).

The firmware's pins, counts, timing and limits are in one header, ``rig.h``; :func:`header`
reads its ``#define`` lines, so the harness drives the pins the firmware reads.

On the bench, simavr runs the firmware (interrupts, timers and UART as on the chip) and the
harness (``pendsim/avr/harness.c``) drives its encoder pins and reads its motor pins, in step
with MuJoCo:

- Each control period is :data:`SPLIT` physics steps of its own (125 µs, RK4), and the AVR
  runs the same cycles as each step. A step's edges follow the rig's motion over it,
  extrapolated from its position and velocity at the step's start, at the cycles that motion
  crosses each count (quadrature: channel A leads B counting up); what the extrapolation
  missed (a small fraction of a count) comes early in the next step.
- The motor's voltage over a step is the supply times the PWM pin's high time in it, signed
  by the direction pin (the H-bridge's average; the inductance is neglected, as in the rig's
  model): the input the firmware's pins give, at the cycle it gives it.
- The firmware's sample instants (its Timer2 interrupt, seen on the sample pin it toggles)
  fall :data:`GUARD` cycles into a step, so a step's edges are in before its counts are taken.
  A sample's state is the rig's at the start of that step (12.5 µs before the instant).

A balance run starts with the rig at power-up (the cart centred, the pendulum hanging, at
rest); a hand lifts it to the scenario's start in :data:`LIFT` s and holds it until the
firmware arms (``rig.h``: ARM_SAMPLES within the arming window); the rig is let go at the
start of the step of the sample it arms at, which is the run's time 0. An excitation run
starts at power-up, time 0 at the first sample.
"""

from __future__ import annotations

import json
import re
import shutil
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pendsim import avr, export, rigs, serial_log
from pendsim.avr import pins
from pendsim.errors import InputError
from pendsim.files import atomic_path, write_text
from pendsim.loads import disturbance_forces
from pendsim.mjstate import StateMap
from pendsim.params import RigParams
from pendsim.physics import StepPhysics
from pendsim.rig import Rig
from pendsim.runs import Trajectory

RIGS = ("cartpole",)
MODES = ("balance", "excite")
TARGET = "atmega2560"
SPLIT = 8  # physics steps (and AVR runs) per control period
GUARD = 200  # cycles from a step's start to the sample instant in it
POINTS = 4  # points per step at which the extrapolated motion is turned into edges
LIFT = 0.5  # s: the hand lifts the rig from power-up to the start
ARM_TIMEOUT = 2.0  # s after the lift: a firmware that has not armed by then is an error
DIAGNOSTICS = ("worst_latency", "worst_loop", "overruns", "encoder_errors", "dropped_lines")
STOPS = {0: "", 1: "rail end", 2: "pendulum lost"}
ENCODERS = (("CART", "slider_encoder"), ("PENDULUM", "hinge_encoder"))
_PACKAGE_DIR = Path(__file__).resolve().parent


def source_dir(rig: str = "cartpole") -> Path:
    """The firmware's sources: the wheel's copy (``pendsim/_firmware``) or the checkout's."""
    for candidate in (_PACKAGE_DIR / "_firmware" / rig, _PACKAGE_DIR.parent / "firmware" / rig):
        if (candidate / "main.c").is_file():
            return candidate
    raise FileNotFoundError(f"pendsim's {rig} firmware was not found")


def header(rig: str = "cartpole") -> dict[str, str]:
    """``rig.h``'s ``#define NAME VALUE`` lines (the value without its comment)."""
    found = {}
    text = (source_dir(rig) / "rig.h").read_text(encoding="utf-8")
    for match in re.finditer(r"^#define (\w+) ([^/\n]+?)\s*(?:/\*.*)?$", text, re.MULTILINE):
        found[match.group(1)] = match.group(2)
    return found


def constant(values: dict[str, str], name: str) -> int:
    """An integer ``#define`` (its C suffix dropped)."""
    return int(values[name].rstrip("UL"))


def _pin(values: dict[str, str], port: str, bit: str) -> str:
    # "PIND"/"PORTB" and a bit as the harness names a pin: "D0", "B5"
    return values[port][-1] + str(constant(values, bit))


def check_rig(rig: Rig) -> None:
    """``InputError`` unless ``rig`` has a firmware."""
    if rig.name not in RIGS:
        raise InputError(f"rig must be one of: {', '.join(RIGS)} (a firmware); got {rig.name!r}")


def check_mode(mode: str, design: str | None) -> None:
    """``InputError`` for a mode not in :data:`MODES`, or a design missing or not used."""
    if mode not in MODES:
        raise InputError(f"--mode must be one of: {', '.join(MODES)}; got {mode!r}")
    if mode == "balance" and design is None:
        raise InputError("--design is needed with --mode balance (the law the firmware runs)")
    if mode == "excite" and design is not None:
        raise InputError("--design is not used with --mode excite (it runs no law)")


def build_header(rig: Rig, design: str | None, mode: str) -> str:
    """``build.h``: the mode and the law's names (none for an excitation)."""
    lines = ["/* build.h: written by pendsim firmware. */"]
    if design is None:
        lines += [f'#define BUILD_NAME "{rig.name}, {mode}"', "#define MODE_EXCITE"]
        return "\n".join(lines) + "\n"
    name = export.prefix(rig, design)
    lines += [
        f'#define BUILD_NAME "{rig.name}/{design} fixed point, {mode}"',
        "#define MODE_BALANCE",
        f'#include "{name}.h"',
        f"#define LAW_STATE {name}_state",
        f"#define LAW_INIT {name}_init",
        f"#define LAW_STEP {name}_step",
    ]
    return "\n".join(lines) + "\n"


@dataclass(frozen=True, kw_only=True)
class Build:
    """A built firmware: its folder (every source, ``firmware.elf``, ``firmware.hex``), what
    it takes of the chip, and where its diagnostics live."""

    rig: str
    design: str | None
    mode: str
    firmware: avr.Firmware
    hex: Path
    symbols: dict[str, int]

    def summary(self) -> dict:
        """The build as plain data (``firmware.json``)."""
        target = self.firmware.target
        return {
            "rig": self.rig,
            "design": self.design,
            "mode": self.mode,
            "target": target.name,
            "flash_bytes": self.firmware.flash,
            "flash_share": self.firmware.flash / target.flash,
            "ram_bytes": self.firmware.ram,
            "ram_share": self.firmware.ram / target.ram,
        }


def build(
    rig: str | Rig,
    *,
    design: str | None = None,
    mode: str = "balance",
    params: RigParams | None = None,
    directory: Path | None = None,
) -> Build:
    """The firmware with ``design``'s fixed-point law (``mode`` of :data:`MODES`), built in
    ``directory`` (each file written atomically; default a scratch folder)."""
    rig = rigs.get(rig)
    check_rig(rig)
    check_mode(mode, design)
    avr.require_toolchain()
    files = {name: path.read_text(encoding="utf-8") for name, path in _firmware_files(rig)}
    if design is not None:
        export.check_exportable(rig, design, params, form="fixed", argument="--design")
        files |= export.sources(rig, design, "c", form="fixed", params=params)
    files["build.h"] = build_header(rig, design, mode)
    work = avr.scratch("firmware-")
    for name, text in files.items():
        (work / name).write_text(text, encoding="utf-8")
    target = avr.TARGETS[TARGET]
    c_files = [work / name for name in files if name.endswith(".c")]
    built = avr.compile_firmware(c_files, [work], target, work / "firmware.elf")
    avr.run_tool(["avr-objcopy", "-O", "ihex", "-R", ".eeprom", str(built.elf),
                  str(work / "firmware.hex")], "avr-objcopy")  # fmt: skip
    found = avr.symbols(built.elf)
    if directory is not None:
        for name in [*files, "firmware.elf", "firmware.hex"]:
            with atomic_path(directory / name) as temporary:
                shutil.copyfile(work / name, temporary)
        built = avr.Firmware(
            elf=directory / "firmware.elf", target=target, flash=built.flash, ram=built.ram
        )
        work = directory
    result = Build(
        rig=rig.name, design=design, mode=mode, firmware=built, hex=work / "firmware.hex",
        symbols=found,
    )  # fmt: skip
    if directory is not None:
        write_text(directory / "firmware.json", json.dumps(result.summary(), indent=2) + "\n")
    return result


def _firmware_files(rig: Rig) -> list[tuple[str, Path]]:
    folder = source_dir(rig.name)
    return [(path.name, path) for path in sorted(folder.iterdir()) if path.suffix in (".c", ".h")]


def wiring(rig: str = "cartpole") -> pins.Wiring:
    """The firmware's pins, counts and period, from ``rig.h``."""
    values = header(rig)
    return pins.Wiring(
        encoders=tuple(
            (_pin(values, f"{e}_ENCODER_INPUT", f"{e}_A_BIT"),
             _pin(values, f"{e}_ENCODER_INPUT", f"{e}_B_BIT"))
            for e, _ in ENCODERS
        ),
        names=tuple(sensor for _, sensor in ENCODERS),
        boot=(0, constant(values, "PENDULUM_BOOT_COUNT")),
        pwm=_pin(values, "MOTOR_PWM_PORT", "MOTOR_PWM_BIT"),
        direction=_pin(values, "MOTOR_DIR_PORT", "MOTOR_DIR_BIT"),
        strobe=_pin(values, "SAMPLE_PORT", "SAMPLE_BIT"),
        period=constant(values, "PERIOD_CYCLES"),
    )  # fmt: skip


def bench(built: Build, *, pty: bool = False) -> pins.Bench:
    """``built`` running in simavr on its rig's wiring (a context manager)."""
    return pins.Bench(built.firmware, wiring(built.rig), built.symbols, pty=pty)


@dataclass(frozen=True)
class BenchRun:
    """A run of the firmware on the MuJoCo rig: per sample from time 0, the rig's state at the
    sample's instant and the voltage its pins gave over the period; the firmware's whole
    serial stream (from power-up), the sample it armed at, and its diagnostics."""

    time: np.ndarray
    states: np.ndarray  # (N, 4): MuJoCo's [qpos; qvel]
    voltage: np.ndarray  # (N,)
    stream: bytes
    first_sample: int  # the firmware's sequence number at time 0
    diagnostics: dict[str, int]
    stop: str  # "" if the motor was never stopped; else why
    state_names: tuple[str, ...] = field(default=())

    def lines(self) -> list[bytes]:
        """The stream's complete lines, each with its end of line (the run may end while a
        line is on the wire, as a port closed mid-line)."""
        return [line for line in self.stream.splitlines(keepends=True) if line.endswith(b"\n")]

    def log(self) -> serial_log.Log:
        """The stream read as ``pendsim record`` reads it."""
        return serial_log.read_log(self.lines(), len(ENCODERS), period=self.period)

    @property
    def period(self) -> float:
        """The control period, s."""
        return float(self.time[1] - self.time[0]) if len(self.time) > 1 else 0.0

    def samples(self) -> tuple[np.ndarray, np.ndarray]:
        """The firmware's counts ``(N, 2)`` and u_q ``(N,)`` at each sample from time 0, as
        its log has them."""
        log = self.log()
        at = {int(q): i for i, q in enumerate(log.seq)}
        rows = [at[(self.first_sample + k) % serial_log.SEQUENCE] for k in range(len(self.time))]
        return log.counts[rows], log.u_q[rows]

    def stop_time(self) -> float | None:
        """When the firmware stopped the motor: the time of the first sample after its stop
        message (None: it never did)."""
        log = self.log()
        stops = [line for line, text in log.messages if text.startswith("stop")]
        after = [i for i, line in enumerate(log.line) if stops and line > stops[0]]
        if not after:
            return None
        return (int(log.seq[after[0]]) - self.first_sample) % serial_log.SEQUENCE * self.period

    def figures(self) -> dict:
        """The run's figures as plain data (``bench.json``): the firmware's diagnostics, in
        cycles and in shares of the period, its stop, its samples."""
        period = round(self.period * avr.TARGETS[TARGET].frequency)
        return {
            **self.diagnostics,
            "period_cycles": period,
            "worst_latency_share": self.diagnostics["worst_latency"] / period,
            "worst_loop_share": self.diagnostics["worst_loop"] / period,
            "first_sample": self.first_sample,
            "samples": len(self.time),
            "stop": self.stop,
            "stop_time": self.stop_time(),
        }

    def summary_line(self) -> str:
        """One line for the terminal."""
        f = self.figures()
        stopped = (
            "the motor never stopped"
            if not f["stop"]
            else f"the motor stopped at {f['stop_time']:.3f} s: {f['stop']}"
        )
        return (
            f"{f['samples']} samples from sample {f['first_sample']}: worst latency "
            f"{f['worst_latency']} cycles ({100 * f['worst_latency_share']:.1f} % of the "
            f"period), worst loop {f['worst_loop']} ({100 * f['worst_loop_share']:.1f} %); "
            f"{f['overruns']} overruns, {f['encoder_errors']} encoder errors, "
            f"{f['dropped_lines']} dropped lines; {stopped}"
        )

    def trajectory(self, rig: Rig, params: RigParams | None = None) -> Trajectory:
        """The run as a :class:`Trajectory`: the rig's state, the readings the firmware took
        (its counts), the input it asked for (u_q) and the one its pins gave (u)."""
        params = rig.Params() if params is None else params
        counts, u_q = self.samples()
        steps = [rig.encoder_resolutions(params)[s] for _, s in ENCODERS]
        columns = ("time", *self.state_names, *(s for _, s in ENCODERS), "r", "u_cmd", "u")
        data = np.column_stack(
            [self.time, self.states, counts * steps, np.zeros(len(self.time)),
             u_q * params.u_max / serial_log.INT16, self.voltage]
        )  # fmt: skip
        return Trajectory(columns=columns, data=data, state_names=self.state_names)


def run_bench(
    rig: str | Rig,
    built: Build,
    *,
    duration: float,
    start: Sequence[float] | np.ndarray | None = None,
    disturbances: Sequence = (),
    plant_params: RigParams | None = None,
    pty: bool = False,
    on_port=None,
) -> BenchRun:
    """``built`` in simavr for ``duration`` s on the MuJoCo rig with ``plant_params``: a
    balance firmware from ``start`` (MuJoCo's ``[qpos; qvel]``) once armed, an excitation
    from power-up; ``disturbances`` as in a scenario. With ``pty``, the UART goes to a
    pseudo-terminal whose path is given to ``on_port`` before the run starts."""
    rig = rigs.get(rig)
    params = rig.Params() if plant_params is None else plant_params
    model = rig.build_model(params)
    steps = np.array([rig.encoder_resolutions(params)[s] for _, s in ENCODERS])
    h = rig.control_period
    boot = np.array([0.0, np.pi, 0.0, 0.0])  # power-up: centred, hanging, at rest
    x0 = boot if start is None else np.asarray(start, dtype=float)
    names = StateMap.of(model)
    pushes = [[(int(model.joint(d.joint).dofadr[0]), d) for d in disturbances]]
    model.opt.timestep = h / SPLIT
    n = round(duration / h)
    states, voltage = np.empty((n, len(x0))), np.zeros(n)
    with pins.Bench(built.firmware, wiring(built.rig), built.symbols, pty=pty) as bench:
        if on_port is not None:
            on_port(bench.port)
        period = bench.period
        length = period // SPLIT
        first = bench.run(2 * period)  # the firmware's set-up and its first sample
        stream = bytearray(first.data)
        sample, seq = first.last + period, 2  # the coming sample's instant and number
        bench.run(sample - GUARD)
        physics = None if built.mode == "balance" else StepPhysics(model, x0, names)
        first_sample = None if physics is None else seq
        lifted = _lift(boot[:2], x0[:2], round(LIFT / h) * SPLIT)
        hand_limit = round((LIFT + ARM_TIMEOUT) / h) * SPLIT
        changes, last, steps_run, k = 0, 0, 0, 0  # k: samples since time 0
        late = 0  # cycles: the latest a sample strobe came after the first one's rhythm
        while k < n:
            j = steps_run % SPLIT  # the step within sample seq's period
            begin = sample - GUARD + j * length
            if physics is None:  # the hand: lift, then hold still
                i = min(steps_run, len(lifted) - 2)
                path = lambda t, a=lifted[i], b=lifted[i + 1]: a + (b - a) * t * SPLIT / h  # noqa: E731
            else:
                x = np.array(physics.state())
                if j == 0:
                    states[k] = x
                path = lambda t, q=x[:2], v=x[2:]: q + v * t  # noqa: E731
            got = bench.run(begin + length, _edges(bench, path, begin, length, steps, h))
            stream.extend(got.data)
            changes, last = changes + got.changes, got.last or last
            volts = params.u_max * (got.plus - got.minus) / length
            if physics is None and j == 0 and bench.peek("mode", 1) != 0:
                # armed at this sample: let go from this step's start, which is time 0
                physics, first_sample = StepPhysics(model, x0, names), seq
                states[0] = x0
            if physics is not None:
                t = (k * SPLIT + j) * h / SPLIT
                forces = disturbance_forces(pushes, t, h / SPLIT, 1, model.nv)[0]
                physics.advance(volts, 1, forces if disturbances else None)
                voltage[k] += volts / SPLIT
            steps_run += 1
            if j == SPLIT - 1:  # the period is over: its sample came once, in its first step
                if changes != 1 or not -GUARD < last - sample < length - GUARD:
                    raise RuntimeError(
                        f"the firmware's sample {seq} came at cycle {last} ({changes} changes "
                        f"of its sample pin), expected one within the step of {sample}"
                    )
                late = max(late, last - sample)
                changes, sample, seq = 0, sample + period, seq + 1
                k += physics is not None
            if physics is None and steps_run >= hand_limit:
                raise RuntimeError("the firmware did not arm: the start is outside rig.h's window")
        diagnostics = {name: bench.peek(name) for name in DIAGNOSTICS}
        diagnostics["worst_sample_delay"] = late
        stop = STOPS[bench.peek("stop_reason", 1)]
    assert first_sample is not None
    return BenchRun(
        time=np.arange(n) * h,
        states=states,
        voltage=voltage,
        stream=bytes(stream),
        first_sample=first_sample,
        diagnostics=diagnostics,
        stop=stop,
        state_names=names.state_names,
    )


def excitation_duration(rig: Rig) -> float:
    """An excitation firmware's run: its rest, its input (``rig.h``), and 0.5 s of free
    response after, s."""
    values = header(rig.name)
    samples = constant(values, "SETTLE_SAMPLES") + constant(values, "EXCITE_SAMPLES")
    return samples * rig.control_period + 0.5


def _edges(bench: pins.Bench, path, start: int, length: int, steps: np.ndarray, h: float) -> list:
    # both encoders' edges over one physics step from cycle start: each at the count of
    # path(τ) at POINTS points of the step
    cycles = [start + round(length * (m + 1) / POINTS) for m in range(POINTS)]
    positions = [path(h / SPLIT * (m + 1) / POINTS) for m in range(POINTS)]
    edges = []
    for i in range(2):
        targets = [round(float(p[i]) / steps[i]) for p in positions]
        edges += bench.move(i, list(zip(cycles, targets, strict=True)))
    return edges


def _lift(start: np.ndarray, end: np.ndarray, samples: int) -> np.ndarray:
    # the hand's path, one position per sample: a straight line in joint space
    share = np.minimum(np.arange(samples + 1) / samples, 1.0)[:, None]
    return start + (end - start) * share


__all__ = [
    "DIAGNOSTICS",
    "GUARD",
    "MODES",
    "RIGS",
    "SPLIT",
    "BenchRun",
    "Build",
    "bench",
    "build",
    "build_header",
    "excitation_duration",
    "header",
    "run_bench",
    "source_dir",
    "wiring",
]

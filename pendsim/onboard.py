"""A design's exported law on the rig's own processor (``pendsim export --target``): built for
an AVR with avr-gcc, run in simavr on a recorded closed loop's readings, its cycles per step,
time, share of the period, flash and RAM measured.

Each sample goes to the firmware (``pendsim/avr/firmware.c``) as one UART frame: the step's
arguments as their C types (float32 readings and reference for ``float32``; int32 counts and
an int16 reference for ``fixed``), and comes back as the input and the step's cycles
(Timer1 at clk/1). The figures are over every sample of :func:`pendsim.export.recording`.
"""

from __future__ import annotations

import struct
from dataclasses import asdict, dataclass

import numpy as np

from controllers.fixed import FixedStep
from pendsim import avr, export, rigs
from pendsim.designs import runnable_law
from pendsim.params import RigParams
from pendsim.rig import Rig

HOST = "host"
TARGETS = (HOST, *avr.TARGETS)
FIT_SHARE = 0.5  # a law fits its processor when its worst step takes at most this share


@dataclass(frozen=True)
class Wire:
    """How one sample travels: the frame's bytes from a reading and a reference, and the
    input from the reply's bytes."""

    form: str
    n_readings: int
    fixed: FixedStep | None

    @property
    def in_bytes(self) -> int:
        """Bytes of a frame's payload."""
        return 4 * (self.n_readings + 1) if self.fixed is None else 4 * self.n_readings + 2

    @property
    def out_bytes(self) -> int:
        """Bytes of the returned input."""
        return 4 if self.fixed is None else 2

    def frame(self, y: np.ndarray, r: float) -> bytes:
        """The payload for readings ``y`` (physical units) and reference ``r``."""
        if self.fixed is None:
            return struct.pack(f"<{self.n_readings + 1}f", *np.asarray(y, dtype=float), r)
        counts = self.fixed.counts(y)
        return struct.pack(f"<{self.n_readings}ih", *counts, self.fixed.encode_reference(r))

    def input(self, output: bytes) -> float:
        """The input (physical units) in a reply's bytes."""
        if self.fixed is None:
            return float(struct.unpack("<f", output)[0])
        return struct.unpack("<h", output)[0] * self.fixed.input_scale


def wire(rig: Rig, design: str, form: str, params: RigParams | None = None) -> Wire:
    """The :class:`Wire` of ``design``'s law in ``form``."""
    law = runnable_law(rig, design, params)
    export.check_form(form, law)
    fixed = export.fixed_form(rig, design, params) if form == "fixed" else None
    return Wire(form=form, n_readings=len(law.signals.outputs), fixed=fixed)


def glue(name: str, link: Wire) -> str:
    """``glue.h`` for the firmware: the law's header, state, init, and the step on the
    unpacked frame (the unpacking outside the timed call)."""
    p = link.n_readings
    reading, reference, out = (
        ("float", "float", "float") if link.fixed is None else ("int32_t", "int16_t", "int16_t")
    )
    return f"""/* glue.h: {name} for pendsim's firmware (generated). */
#include <string.h>
#include "{name}.h"

#define LAW_STATE {name}_state
#define LAW_IN_BYTES {link.in_bytes}
#define LAW_OUT_TYPE {out}

static {reading} law_readings[{p}];
static {reference} law_reference;

static void law_init(LAW_STATE *s)
{{
    {name}_init(s);
}}

static void law_unpack(const uint8_t *frame)
{{
    memcpy(law_readings, frame, sizeof law_readings);
    memcpy(&law_reference, frame + sizeof law_readings, sizeof law_reference);
}}

static LAW_OUT_TYPE law_step(LAW_STATE *s)
{{
    return {name}_step(s, law_readings, law_reference);
}}
"""


def firmware(
    rig: Rig, design: str, form: str, target: avr.Target, params: RigParams | None = None
) -> tuple[avr.Firmware, Wire]:
    """The firmware of ``design``'s law in ``form`` for ``target``, and its wire."""
    link = wire(rig, design, form, params)
    files = export.sources(rig, design, "c", form=form, params=params)
    return avr.build_firmware(files, glue(export.prefix(rig, design), link), target), link


@dataclass(frozen=True)
class Measurement:
    """A law's cost on a processor, over every sample of the recording."""

    rig: str
    design: str
    form: str
    target: str
    board: str
    frequency_hz: int
    period_s: float
    samples: int
    cycles_mean: float
    cycles_worst: int
    time_worst_s: float
    share_of_period: float  # the worst step's
    fits: bool  # the worst step within FIT_SHARE of the period
    flash_bytes: int
    flash_share: float
    ram_bytes: int  # static: .data + .bss (the stack not counted)
    ram_share: float

    def line(self) -> str:
        """One line for the terminal."""
        return (
            f"{self.rig}/{self.design} {self.form} on the {self.target} at "
            f"{self.frequency_hz / 1e6:g} MHz: {self.cycles_mean:.0f} cycles mean, "
            f"{self.cycles_worst} worst = {self.time_worst_s * 1e3:.3f} ms, "
            f"{100 * self.share_of_period:.1f} % of {self.period_s * 1e3:g} ms "
            f"({'fits' if self.fits else 'does not fit'}: at most {100 * FIT_SHARE:g} %); "
            f"flash {self.flash_bytes} B ({100 * self.flash_share:.1f} %), "
            f"RAM {self.ram_bytes} B ({100 * self.ram_share:.1f} %)"
        )

    def as_dict(self) -> dict:
        """The figures as plain data (``export.json``)."""
        return asdict(self)


def measure(
    rig: str | Rig,
    design: str,
    target: str,
    *,
    form: str = "float32",
    params: RigParams | None = None,
) -> Measurement:
    """``design``'s law in ``form`` built for ``target`` (one of ``avr.TARGETS``) and run in
    simavr on every sample of its recording."""
    rig = rigs.get(rig)
    chip = avr.target(target)
    avr.require_toolchain()
    law = runnable_law(rig, design, params)
    built, link = firmware(rig, design, form, chip, params)
    record = export.recording(rig, design, params)
    frames = [
        link.frame(y, float(r)) for y, r in zip(record.readings, record.references, strict=True)
    ]
    replies = avr.replay(built, frames, link.out_bytes)
    cycles = np.array([reply.cycles for reply in replies])
    worst = int(np.max(cycles))
    seconds = worst / chip.frequency
    return Measurement(
        rig=rig.name,
        design=design,
        form=form,
        target=chip.name,
        board=chip.board,
        frequency_hz=chip.frequency,
        period_s=law.dt,
        samples=len(cycles),
        cycles_mean=float(np.mean(cycles)),
        cycles_worst=worst,
        time_worst_s=seconds,
        share_of_period=seconds / law.dt,
        fits=seconds <= FIT_SHARE * law.dt,
        flash_bytes=built.flash,
        flash_share=built.flash / chip.flash,
        ram_bytes=built.ram,
        ram_share=built.ram / chip.ram,
    )


__all__ = ["FIT_SHARE", "HOST", "TARGETS", "Measurement", "Wire", "firmware", "measure", "wire"]

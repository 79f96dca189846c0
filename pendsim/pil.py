"""Processor in the loop (``pendsim pil``): a design's exported law running on a simulated AVR
(simavr), the plant in MuJoCo, one scenario.

Each sample the rig's readings go to the firmware over its UART as one frame (at
:data:`pendsim.avr.BAUD`), and the input comes back when the AVR has computed and sent it: the
plant keeps its previous input until the reply's last byte is in (the frame's bytes, the step's
cycles, the reply's bytes), then takes the new one from the next physics step. A reply that is
not in by the next sample is a missed deadline: that sample is not sent (the firmware is still
busy, as a timer-driven loop that overruns skips a tick), and the input arrives in a later
period. Every sample's cycles, latency and deadline are logged (:class:`Sample`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from controllers.laws import Opaque, Signals, Step
from pendsim import avr, onboard, rigs, scenarios
from pendsim.designs import runnable_law
from pendsim.errors import InputError
from pendsim.files import write_text
from pendsim.params import RigParams
from pendsim.rig import Rig

SAMPLE_COLUMNS = ("time", "sent", "cycles", "latency", "arrival", "missed")


@dataclass(frozen=True)
class Sample:
    """One control sample on the processor: whether its readings were sent (not while an
    earlier step is still computing), the cycles of the step whose reply came in during this
    period (0: none came), that reply's latency from its own sample and its arrival after
    this one (s; NaN: none), and whether this period ended with a step still unanswered (a
    missed deadline). The plant takes the reply's input from ``arrival`` on."""

    time: float
    sent: bool
    cycles: int
    latency: float
    arrival: float
    missed: bool


@dataclass(eq=False)
class ProcessorLaw(Opaque):
    """A law whose every step runs on a :class:`pendsim.avr.Board` (one run, once, in order;
    its state is the sample count, the rest lives on the simulated chip). It declares its
    input's arrival (:class:`controllers.laws.LateInput`)."""

    board: avr.Board
    wire: onboard.Wire
    dt: float
    signals: Signals
    log: list[Sample] = field(default_factory=list)
    _start: int = 0  # the cycle of sample 0
    _pending: int | None = None  # the sample whose step is still computing
    _u: float = 0.0  # the input the plant has once this period's reply is in
    _delay: float = 0.0

    @property
    def period(self) -> int:
        """CPU cycles per control period."""
        return round(self.dt * self.board.firmware.target.frequency)

    def initial_state(self, batch: int | None = None) -> int:
        """Sample 0; the chip's clock from now on counts the samples."""
        if batch is not None:
            raise InputError("a processor in the loop runs one run at a time")
        self._start = self.board.cycle
        return 0

    def input_delay(self, state: int) -> float:
        """Seconds after the last sample at which its period's reply came in (0: none)."""
        return self._delay

    def step(self, state: int, y, r=0.0) -> Step:
        """Sample ``state``: send the readings if the chip is free, run it one period."""
        k = int(state)
        start = self._start + k * self.period
        sent = self._pending is None
        if sent:
            self.board.send(self.wire.frame(np.asarray(y, dtype=float), float(r)))
            self._pending = k
        replies = self.board.run(start + self.period)
        self._delay, cycles, latency, arrival = 0.0, 0, float("nan"), float("nan")
        if replies:
            (reply,) = replies  # one frame in flight at a time
            assert self._pending is not None  # a reply answers the frame in flight
            asked = self._start + self._pending * self.period
            frequency = self.board.firmware.target.frequency
            self._u = self.wire.input(reply.output)
            self._delay = arrival = (reply.arrival - start) / frequency
            cycles, latency = reply.cycles, (reply.arrival - asked) / frequency
            self._pending = None
        missed = self._pending is not None
        self.log.append(Sample(k * self.dt, sent, cycles, latency, arrival, missed))
        return Step(k + 1, np.array([self._u]), np.zeros(0))


@dataclass(frozen=True)
class Result:
    """A processor-in-the-loop run: the scenario's result and every sample's log."""

    run: scenarios.Result
    samples: list[Sample]

    @property
    def missed(self) -> int:
        """Missed deadlines."""
        return sum(s.missed for s in self.samples)

    def latencies(self) -> np.ndarray:
        """Every reply's latency, s."""
        return np.array([s.latency for s in self.samples if s.cycles])

    def table(self) -> str:
        """The log as CSV text."""
        rows = [",".join(SAMPLE_COLUMNS)]
        rows += [
            f"{s.time:.6f},{int(s.sent)},{s.cycles},{s.latency:.9g},{s.arrival:.9g},{int(s.missed)}"
            for s in self.samples
        ]
        return "\n".join(rows) + "\n"


def run_pil(
    rig: str | Rig,
    design: str,
    scenario: str,
    target: str,
    *,
    form: str = "fixed",
    duration: float | None = None,
    params: RigParams | None = None,
    firmware: avr.Firmware | None = None,
) -> Result:
    """``scenario`` on the MuJoCo rig with ``design``'s law in ``form`` on ``target`` in
    simavr (``firmware``: one built already, with the wire of ``design`` in ``form``)."""
    rig = rigs.get(rig)
    chip = avr.target(target)
    rig.scenario(scenario)  # an unknown one fails before the build
    law = runnable_law(rig, design, params)
    link = onboard.wire(rig, design, form, params)
    if firmware is None:
        firmware, _ = onboard.firmware(rig, design, form, chip, params)
    cycles = law.dt * chip.frequency
    if abs(cycles - round(cycles)) > 1e-6:
        raise InputError(f"the period {law.dt} s is not a whole number of {chip.name} cycles")
    signals = law.signals.without_estimates()
    with avr.Board(firmware, link.out_bytes) as board:
        processor = ProcessorLaw(board=board, wire=link, dt=law.dt, signals=signals)
        result = scenarios.run_scenario(
            rig,
            scenario,
            duration=duration,
            design_params=params,
            plant_params=params,
            law=processor,
        )
    return Result(run=result, samples=processor.log)


def write_samples(result: Result, directory: Path) -> Path:
    """``samples.csv`` (atomically); its path."""
    return write_text(directory / "samples.csv", result.table())


__all__ = ["SAMPLE_COLUMNS", "ProcessorLaw", "Result", "Sample", "run_pil", "write_samples"]

"""Processor in the loop: every exportable design's law on the simulated ATmega2560 ends its
scenario where the Python law ends with the same input latency; the chip's run is its Python
twin's (the same integers, each input from the cycle its reply came in) to the bit; a law slower
than its period misses deadlines and its input arrives late by what the chip took; bad input
in one line."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest

from controllers.delayed import Delayed
from controllers.fixed import FixedLaw
from controllers.laws import Opaque, Step
from pendsim import avr, export, onboard, pil, rigs, scenarios
from pendsim.designs import designs_for
from tests.conftest import cli_error, quantisation_bound
from tests.test_export import CASES, _equilibrium_name, _operating_state, _worst

# each design's balance scenario (a start off the operating point, no swing-up)
SCENARIO = {"cartpole": "disturbance", "double_cartpole": "balance", "dfki_pendubot": "balance"}
UNAM = {"lqr_down_up": "balance_down_up", "lqr_up_down": "balance_up_down"}
DURATION = 4.0  # s: the last second is judged (before the cart-pole's kick at 4 s)
IDS = [f"{s}-{d}" for s, d in CASES]


def _scenario(system: str, design: str) -> str:
    return UNAM.get(design, "balance") if system == "unam_double_pendulum" else SCENARIO[system]


def _form(design: str) -> str:
    return "float32" if design == "pid" else "fixed"


@pytest.mark.slow
@pytest.mark.parametrize(("system", "design"), CASES, ids=IDS)
def test_on_the_chip_every_design_ends_where_python_ends_with_its_latency(
    toolchain,
    system,
    design,
):
    # The chip's latency is the same every sample (its arithmetic does not branch, to a few
    # cycles for float32); the Python law given that latency (Delayed) is the reference. The
    # two runs' excursions over the last second agree within the band the encoders' counts
    # allow the linear loop, as everywhere (tests/test_export.py): neither goes further than
    # the other by more than that.
    rig = rigs.get(system)
    law = designs_for(system)[design].law
    name = _scenario(system, design)
    result = pil.run_pil(rig, design, name, "atmega2560", form=_form(design), duration=DURATION)
    assert result.missed == 0  # every design fits its period in the form it is run
    latency = result.latencies()
    assert np.ptp(latency) <= 0.1 * law.dt  # a few hundred cycles (the PID branches)
    assert float(np.max(latency)) < law.dt
    python = scenarios.run_scenario(
        rig, name, duration=DURATION, law=Delayed(law, float(np.median(latency)))
    )
    target = _operating_state(system, law)
    late = result.run.trajectory["time"] >= DURATION - 1.0
    chip = _worst(rig, result.run.trajectory.states[late], target)
    if design == "pid":  # the PID holds θ only: within 4 counts, as in Python
        step = rig.encoder_resolutions()["hinge_encoder"]
        assert np.max(np.abs(result.run.trajectory["hinge"][late])) < 4 * step
        return
    fixed = export.fixed_form(rig, design)
    counts = rig.encoder_resolutions()
    steps = [counts[s] or scale for s, scale in zip(law.signals.outputs, fixed.reading_scale,
                                                     strict=True)]  # fmt: skip
    band = 1.5 * quantisation_bound(system, law, at=_equilibrium_name(system, law), steps=steps)
    reference = _worst(rig, python.trajectory.states[late], target)
    assert np.all(np.abs(chip - reference) <= band), (chip, reference, band)


@dataclass(eq=False)
class Twin(Opaque):
    """The chip's fixed-point law run in Python as the chip ran it: readings taken where the
    chip took them, each input from the instant its reply came in (the chip's log)."""

    law: FixedLaw
    samples: list[pil.Sample]
    state: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    applied: float = 0.0
    coming: float = 0.0
    delay: float = 0.0

    @property
    def dt(self):
        return self.law.dt

    @property
    def signals(self):
        return self.law.signals

    def initial_state(self, batch=None):
        self.state = self.law.initial_state()
        return 0

    def step(self, k, y, r=0.0):
        sample = self.samples[k]
        if sample.sent:
            self.state, u, _ = self.law.step(self.state, y, r)
            self.coming = float(u[0])
        self.delay = 0.0
        if sample.cycles:
            self.applied, self.delay = self.coming, sample.arrival
        return Step(k + 1, np.array([self.applied]), np.zeros(0))

    def input_delay(self, state):
        return self.delay


def _twin_run(system, design, name, result, duration):
    rig = rigs.get(system)
    law = designs_for(system)[design].law
    twin = Twin(FixedLaw.of(export.fixed_form(rig, design), law), result.samples)
    return scenarios.run_scenario(rig, name, duration=duration, law=twin).trajectory


@pytest.mark.parametrize(
    ("system", "design"),
    [("cartpole", "lqg"), ("double_cartpole", "lqr"), ("unam_double_pendulum", "lqr_up_down"),
     ("dfki_pendubot", "lqr")],
)  # fmt: skip
def test_the_chip_runs_its_python_twin_to_the_bit(toolchain, system, design):
    name = _scenario(system, design)
    result = pil.run_pil(system, design, name, "atmega2560", duration=1.0)
    twin = _twin_run(system, design, name, result, 1.0)
    np.testing.assert_array_equal(result.run.trajectory.data, twin.data)


SLOW = 20_000  # cycles added to each step: 1.25 ms of the cart-pole's 1 ms


def test_a_law_slower_than_its_period_misses_deadlines_and_arrives_late(toolchain):
    rig, design = rigs.get("cartpole"), "lqr"
    chip = avr.TARGETS["atmega2560"]
    link = onboard.wire(rig, design, "fixed")
    name = export.prefix(rig, design)
    call = f"    return {name}_step(s, law_readings, law_reference);"
    glue = onboard.glue(name, link)
    assert call in glue
    glue = glue.replace(call, f"    __builtin_avr_delay_cycles({SLOW}UL);\n{call}")
    slow = avr.build_firmware(export.sources(rig, design, "c", form="fixed"), glue, chip)
    result = pil.run_pil(rig, design, "disturbance", chip.name, duration=0.2, firmware=slow)
    samples = result.samples
    # a step of ~1.4 ms plus its bytes: each reply comes in the period after its frame's, so
    # every other sample is sent, and every sent one misses its deadline
    assert [s.sent for s in samples[:10]] == [True, False] * 5
    assert all(s.missed for s in samples if s.sent)
    assert result.missed == sum(s.sent for s in samples)
    frame_in = (1 + link.in_bytes) * chip.cycles_per_byte
    reply = (1 + link.out_bytes + 4) * chip.cycles_per_byte
    for s in samples:
        if s.cycles:
            assert s.cycles > SLOW
            least = (frame_in + s.cycles + reply) / chip.frequency
            # + the firmware's own work around the step: a receive interrupt per byte, the
            # frame's unpacking, the reply's start (about 880 cycles measured for this frame)
            assert least <= s.latency <= least + 1000 / chip.frequency
            assert s.latency > rig.control_period
            assert s.arrival == pytest.approx(s.latency - rig.control_period, abs=1e-12)
    # and the plant saw each input from then: the twin given those instants is the same run
    twin = _twin_run("cartpole", design, "disturbance", result, 0.2)
    np.testing.assert_array_equal(result.run.trajectory.data, twin.data)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--target", "z80"], "--target must be one of: atmega2560, atmega328p"),
        (["--form", "q15"], "--form must be one of: float32, fixed"),
        (["--design", "swingup"], "does not export"),
        (["--scenario", "nowhere"], "unknown scenario"),
    ],
)
def test_pendsim_pil_refuses_bad_input_in_one_line(capsys, tmp_path, argv, message):
    out = tmp_path / "never"
    base = {"--design": "lqr", "--scenario": "disturbance"}
    for flag, value in zip(argv[::2], argv[1::2], strict=True):
        base[flag] = value
    command = ["pil", "cartpole", *[x for kv in base.items() for x in kv], "--out", str(out)]
    for flag, value in zip(argv[::2], argv[1::2], strict=True):
        if flag not in ("--design", "--scenario"):
            command += [flag, value]
    error = cli_error(capsys, command)
    assert message in error
    assert not out.exists()


def test_pendsim_pil_without_the_toolchain_names_the_packages(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(avr, "SIMAVR_HEADERS", tmp_path / "nowhere")
    out = tmp_path / "never"
    argv = ["pil", "cartpole", "--design", "lqr", "--scenario", "disturbance", "--out", str(out)]
    assert f"apt-get install {avr.PACKAGES}" in cli_error(capsys, argv)
    assert not out.exists()

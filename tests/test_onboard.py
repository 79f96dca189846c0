"""The law on the rig's processor: simavr's cycle counts against instruction sequences of
documented length; the fixed-point form against the float64 law within its derived bound at
every sample of the recorded run and at the extremes of its ranges (no overflow); the same
integers from Python, from the host's C and from the AVR; every balance design of the cart
rigs within a quarter of 1 ms on the ATmega2560 (the UNAM rig's of 5 ms); the fixed-point
closed loop on MuJoCo inside the Python law's band; ``pendsim export --target``."""

from __future__ import annotations

import ctypes
import json
import struct

import numpy as np
import pytest

from controllers.fixed import INT16, STATE_LIMIT, STATE_WORD, FixedLaw
from pendsim import avr, export, onboard, rigs
from pendsim.cli import main
from pendsim.designs import designs_for
from pendsim.simulate import simulate
from tests.conftest import cli_error, quantisation_bound, require_tool
from tests.test_export import CASES, _equilibrium_name, _operating_state, _worst

# observer feedback: the PID stays float32. The pendubot's lqg does not fit the 16-bit form
# (its rig runs its laws on a PC, over CAN): its filter's slowest poles, 0.9906, carry a
# state's rounding for a hundred samples, and the form's bound passes 2 % of the torque range
# (test_the_pendubots_lqg_is_too_slow_a_filter_for_the_fixed_form)
UNFIT = {("dfki_pendubot", "lqg")}
FIXED = [(s, d) for s, d in CASES if d != "pid" and (s, d) not in UNFIT]
IDS = [f"{s}-{d}" for s, d in FIXED]
QUARTER = 0.25  # the budget for the fitting form: a quarter of the period


def _delay_glue(body: str) -> str:
    # a "law" whose step is a known instruction sequence, for the firmware's timing
    return f"""#include <stdint.h>
typedef struct {{ uint8_t unused; }} delay_state;
#define LAW_STATE delay_state
#define LAW_IN_BYTES 1
#define LAW_OUT_TYPE uint8_t
static void law_init(LAW_STATE *s) {{ s->unused = 0; }}
static void law_unpack(const uint8_t *frame) {{ (void)frame; }}
static LAW_OUT_TYPE law_step(LAW_STATE *s) {{ {body} return s->unused; }}
"""


@pytest.mark.parametrize("chip", sorted(avr.TARGETS))
def test_the_firmware_counts_documented_instruction_sequences_exactly(toolchain, chip):
    # NOP is one cycle (the AVR instruction set manual); __builtin_avr_delay_cycles(n) is n
    # (GCC's manual); a step of 100 000 cycles passes Timer1's 16 bits (Timer2 counts the
    # wraps). The step of nothing costs the call and return alone: a constant, taken off.
    target = avr.TARGETS[chip]
    measured = {}
    for label, body in {
        "none": "",
        "nops": '__asm__ __volatile__(".rept 1000\\n\\tnop\\n\\t.endr");',
        "delay": "__builtin_avr_delay_cycles(12345UL);",
        "long": "__builtin_avr_delay_cycles(100000UL);",
    }.items():
        built = avr.build_firmware({}, _delay_glue(body), target)
        replies = avr.replay(built, [b"\x00"] * 3, 1)
        assert len({r.cycles for r in replies}) == 1  # the same every time
        measured[label] = replies[0].cycles
    assert measured["nops"] - measured["none"] == 1000
    assert measured["delay"] - measured["none"] == 12345
    assert measured["long"] - measured["none"] == 100_000
    assert measured["none"] < 20  # a call and a return (4–5 cycles each) and little else


def test_a_reply_arrives_after_the_step_and_its_bytes_at_the_baud_rate(toolchain):
    # 10 bits a byte at 1 Mbaud: 160 cycles a byte at 16 MHz; the reply is 6 bytes here
    target = avr.TARGETS["atmega2560"]
    built = avr.build_firmware({}, _delay_glue("__builtin_avr_delay_cycles(20000UL);"), target)
    with avr.Board(built, 1) as running:
        sent = running.cycle
        running.send(b"\x00")
        replies = running.run(sent + 10 * target.frequency // 1000)
    (reply,) = replies
    frame_in = 2 * target.cycles_per_byte  # the frame's two bytes reach the firmware first
    earliest = sent + frame_in + reply.cycles + 6 * target.cycles_per_byte
    assert earliest <= reply.arrival <= earliest + 400  # and the firmware's own few instructions


@pytest.fixture(scope="module")
def fixed_forms():
    return {(s, d): export.fixed_form(rigs.get(s), d) for s, d in FIXED}


@pytest.mark.parametrize(("system", "design"), FIXED, ids=IDS)
def test_the_fixed_form_is_the_float64_law_within_its_bound_at_every_sample(
    fixed_forms, system, design
):
    # From the Python law's state (encoded) and the same reading, one step each; judged
    # sample by sample, as the float32 C is (tests/test_export.py says why).
    law = designs_for(system)[design].law
    fixed = fixed_forms[(system, design)]
    record = export.recording(rigs.get(system), design)
    ratios = []
    for k, (y, r) in enumerate(zip(record.readings, record.references, strict=True)):
        z = record.states[k]
        u_q, nxt = fixed.evaluate(fixed.encode_state(z), fixed.counts(y), fixed.encode_reference(r))
        _, u, _ = law.step(z, y, float(r))
        bound_u, bound_z = fixed.bound(z, y, float(r))
        gap_u = abs(u_q * fixed.input_scale - float(u[0]))
        gap_z = np.abs(fixed.decode_state(nxt) - record.states[k + 1])
        assert gap_u <= bound_u, (k, gap_u, bound_u)
        assert np.all(gap_z <= bound_z), (k, gap_z, bound_z)
        ratios.append(max(gap_u / bound_u, float(np.max(gap_z / bound_z))))
    assert max(ratios) > 0.05  # the bound is not vacuous: rounding does reach a share of it
    # and it is small beside the input's range: what the integers cost is a few of its LSBs
    assert max(fixed.bound(record.states[0], record.readings[0], 0.0)[0], 0) < 0.02 * (
        fixed.step.u_max
    )


def _extremes(fixed):
    # per row, the integers that drive it hardest either way (each at its limit, with its
    # coefficient's sign), and all at their limits with random signs
    nz, p = fixed.n_state, fixed.n_readings
    limits = np.concatenate([np.full(nz, STATE_WORD), fixed.reading_limit, [INT16]])
    rng = np.random.default_rng(0)
    signs = [np.sign(np.asarray(row.coefficients[: nz + p + 1]) + 0.5)
             for row in (fixed.u_row, *fixed.z_rows)]  # fmt: skip
    signs += [rng.choice([-1.0, 1.0], nz + p + 1) for _ in range(20)]
    for sign in signs:
        for direction in (1, -1):
            q = (direction * sign * limits).astype(np.int64)
            Z = np.clip(q[:nz] * 2**16, -STATE_LIMIT, STATE_LIMIT)
            counts = fixed.reading_op + q[nz : nz + p] * 2  # beyond the range: saturated
            yield Z, counts, int(q[-1])


@pytest.mark.parametrize(("system", "design"), FIXED, ids=IDS)
def test_the_fixed_form_cannot_overflow_at_the_extremes_of_its_ranges(fixed_forms, system, design):
    # FixedStep.evaluate runs Python's unbounded integers and raises if a partial sum leaves
    # int32; the results stay within their declared limits.
    fixed = fixed_forms[(system, design)]
    for Z, counts, r_q in _extremes(fixed):
        u_q, nxt = fixed.evaluate(Z, counts, r_q)
        assert abs(u_q) <= INT16
        assert np.all(np.abs(nxt) <= STATE_LIMIT)


@pytest.fixture(scope="module")
def host_fixed(tmp_path_factory, fixed_forms):
    # the fixed form's C built for this machine (cc, warnings as errors)
    require_tool("cc")
    folder = tmp_path_factory.mktemp("fixed")
    built = {}
    for system, design in FIXED:
        rig = rigs.get(system)
        _, source = export.export(rig, design, "c", folder, form="fixed")
        library = ctypes.CDLL(str(export.compile_library(source, folder)))
        function = getattr(library, f"{export.prefix(rig, design)}_step")
        function.restype = ctypes.c_int16
        function.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_int32), ctypes.c_int16]
        built[(system, design)] = function
    return built


def _host_step(function, Z, counts, r_q):
    state = np.ascontiguousarray(Z, dtype=np.int32)
    readings = np.ascontiguousarray(counts, dtype=np.int32)
    u = function(state.ctypes.data, readings.ctypes.data_as(ctypes.POINTER(ctypes.c_int32)), r_q)
    return int(u), state.astype(np.int64)


@pytest.mark.parametrize(("system", "design"), FIXED, ids=IDS)
def test_the_host_c_computes_the_same_integers_as_python(fixed_forms, host_fixed, system, design):
    fixed = fixed_forms[(system, design)]
    record = export.recording(rigs.get(system), design)
    cases = list(_extremes(fixed))
    Z = np.zeros(fixed.n_state, dtype=np.int64)
    for y, r in zip(record.readings, record.references, strict=True):
        cases.append((Z, fixed.counts(y), fixed.encode_reference(float(r))))
        Z = fixed.evaluate(*cases[-1])[1]
    for Z, counts, r_q in cases:
        u_q, nxt = fixed.evaluate(Z, counts, r_q)
        c_u, c_next = _host_step(host_fixed[(system, design)], Z, counts, r_q)
        assert c_u == u_q
        np.testing.assert_array_equal(c_next, nxt)


# one design of each rig on the Mega, the smallest on the Uno
ON_CHIP = [("cartpole", "lqg", "atmega2560"), ("double_cartpole", "lqr", "atmega2560"),
           ("dfki_pendubot", "lqr", "atmega2560"),
           ("unam_double_pendulum", "observer_digital", "atmega328p")]  # fmt: skip


@pytest.mark.parametrize(("system", "design", "chip"), ON_CHIP)
def test_the_avr_computes_the_same_integers_as_python(toolchain, fixed_forms, system, design, chip):
    # the recorded readings replayed open loop from the initial state, every input to the bit
    fixed = fixed_forms[(system, design)]
    rig = rigs.get(system)
    built, wire = onboard.firmware(rig, design, "fixed", avr.TARGETS[chip])
    record = export.recording(rig, design)
    frames = [
        wire.frame(y, float(r)) for y, r in zip(record.readings, record.references, strict=True)
    ]
    replies = avr.replay(built, frames[:300], wire.out_bytes)
    Z, expected = np.zeros(fixed.n_state, dtype=np.int64), []
    for y, r in zip(record.readings[:300], record.references[:300], strict=True):
        u_q, Z = fixed.evaluate(Z, fixed.counts(y), fixed.encode_reference(float(r)))
        expected.append(u_q)
    assert [struct.unpack("<h", reply.output)[0] for reply in replies] == expected


BALANCE_ON_CHIP = [(s, d) for s, d in FIXED if s != "dfki_pendubot"]


@pytest.mark.slow
@pytest.mark.parametrize(("system", "design"), BALANCE_ON_CHIP,
                         ids=[f"{s}-{d}" for s, d in BALANCE_ON_CHIP])  # fmt: skip
def test_every_balance_design_fits_a_quarter_of_its_period_on_the_mega(toolchain, system, design):
    # simavr's cycles are exact and the same on every machine: a fact about the code, not a
    # timing. The UNAM rig's computer is a PC; its 5 ms is the budget the issue sets.
    measured = onboard.measure(system, design, "atmega2560", form="fixed")
    assert measured.share_of_period <= QUARTER, measured.line()
    assert measured.fits
    assert measured.ram_bytes < 0.1 * avr.TARGETS["atmega2560"].ram


@pytest.mark.parametrize(("system", "design"), FIXED, ids=IDS)
def test_the_fixed_law_closes_the_loop_on_mujoco_inside_the_python_band(
    fixed_forms, system, design
):
    # As the float32 C does (tests/test_export.py): inside what the readings' rounding alone
    # allows the linear loop (1.5× as the balanced scenarios), or the Python run's own
    # excursion. A reading no encoder counts is rounded by the fixed form to its own scale,
    # which is its count here. No allowance for the integers' own errors: measured, they
    # keep the loop within half of that band.
    module = rigs.get(system)
    law = designs_for(system)[design].law
    fixed = fixed_forms[(system, design)]
    x0 = export.start(module, law)
    model = module.build_model()
    c_run = simulate(model, FixedLaw.of(fixed, law), x0, duration=5.0)
    py_run = simulate(model, law, x0, duration=5.0)
    target = _operating_state(system, law)
    late = c_run["time"] >= 3.0
    c_worst = _worst(module, c_run.states[late], target)
    counts = module.encoder_resolutions()
    steps = [counts[s] or scale for s, scale in zip(law.signals.outputs, fixed.reading_scale,
                                                     strict=True)]  # fmt: skip
    band = 1.5 * quantisation_bound(system, law, at=_equilibrium_name(system, law), steps=steps)
    python = _worst(module, py_run.states[late], target)
    assert np.all(c_worst <= np.maximum(band, python)), (c_worst, band, python)


def test_pendsim_export_target_measures_and_writes_export_json(toolchain, tmp_path, capsys):
    out = tmp_path / "mega"
    argv = ["export", "cartpole", "--design", "lqr", "--form", "fixed"]
    assert main([*argv, "--target", "atmega2560", "--out", str(out), "--require-fit"]) == 0
    data = json.loads((out / "export.json").read_text())
    assert data["target"] == "atmega2560"
    assert data["form"] == "fixed"
    assert data["cycles_worst"] >= data["cycles_mean"] > 0
    assert data["share_of_period"] == pytest.approx(data["cycles_worst"] / 16e6 / 1e-3)
    assert data["samples"] == len(export.recording(rigs.get("cartpole"), "lqr").readings)
    assert "fits" in capsys.readouterr().out
    # the float32 double cart-pole takes more than its period: not fitting, status 2
    argv = ["export", "double_cartpole", "--design", "lqr", "--target", "atmega2560"]
    assert main([*argv, "--out", str(tmp_path / "slow"), "--require-fit"]) == 2
    assert json.loads((tmp_path / "slow" / "export.json").read_text())["fits"] is False


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--target", "z80"], "--target must be one of: host, atmega2560, atmega328p"),
        (["--form", "q15"], "--form must be one of: float32, fixed"),
        (["--form", "fixed", "--lang", "json"], "--form fixed is written as C only"),
        (["--require-fit"], "--require-fit needs a --target chip"),
        (["--form", "fixed", "--time"], "--time times the float32 C"),
    ],
)
def test_pendsim_export_refuses_bad_targets_and_forms_in_one_line(capsys, tmp_path, argv, message):
    out = tmp_path / "never"
    error = cli_error(capsys, ["export", "cartpole", "--design", "lqr", "--out", str(out), *argv])
    assert message in error
    assert not out.exists()


def test_a_swing_up_or_a_pid_in_fixed_point_is_refused_in_one_line(capsys, tmp_path):
    argv = ["export", "cartpole", "--design", "swingup", "--target", "atmega2560"]
    error = cli_error(capsys, [*argv, "--out", str(tmp_path / "x")])
    assert "does not export" in error
    error = cli_error(capsys, ["export", "cartpole", "--design", "pid", "--form", "fixed",
                       "--out", str(tmp_path / "y")])  # fmt: skip
    assert "exports as float32 only" in error


def test_a_target_without_its_toolchain_names_the_packages(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(avr, "SIMAVR_HEADERS", tmp_path / "nowhere")
    out = tmp_path / "never"
    error = cli_error(capsys, ["export", "cartpole", "--design", "lqr", "--target", "atmega2560",
                       "--out", str(out)])  # fmt: skip
    assert f"apt-get install {avr.PACKAGES}" in error
    assert not out.exists()


def test_the_pendubots_lqg_is_too_slow_a_filter_for_the_fixed_form():
    # what keeps it out of FIXED: the fixed form's own bound at the recorded run's start
    # passes 2 % of the input range (every other design's is below it)
    system, design = next(iter(UNFIT))
    fixed = export.fixed_form(rigs.get(system), design)
    record = export.recording(rigs.get(system), design)
    bound = fixed.bound(record.states[0], record.readings[0], 0.0)[0]
    assert bound > 0.02 * fixed.step.u_max

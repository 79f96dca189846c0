"""The cart-pole's firmware (firmware/cartpole/) in simavr with the MuJoCo rig on its pins: its
header is the rig's; it counts every encoder edge at twice the rig's top speeds, both ways; its
pins give the input its log says; a balance ends where ``pendsim run`` ends within the band the
encoders and the PWM's levels allow; the rail end and a lost pendulum stop the motor; its log
comes back through a pseudo-terminal as a recording; the bench-to-model loop recovers the bench
rig; bad input is one line."""

from __future__ import annotations

import json
import math
import threading

import numpy as np
import pytest

from pendsim import avr, firmware, identify, rigs, serial_log
from pendsim.declarations import Disturbance
from pendsim.designs import designs_for
from pendsim.recordings import read_recording
from tests.conftest import (
    _l1_bound,
    _loop_with_reading_error,
    cli_error,
    load_script,
    quantisation_bound,
)
from tests.test_export import _equilibrium_name, _operating_state, _worst

RIG = rigs.get("cartpole")
PARAMS = RIG.Params()
STEPS = RIG.encoder_resolutions(PARAMS)
CART, PENDULUM = STEPS["slider_encoder"], STEPS["hinge_encoder"]
FREQUENCY = avr.TARGETS[firmware.TARGET].frequency
START = RIG.from_report(RIG.scenario("disturbance").start)
LEVEL = PARAMS.u_max / 800  # V: one of the PWM's 800 levels


def constant(name: str) -> int:
    return firmware.constant(firmware.header(), name)


def test_the_header_holds_the_rigs_counts_period_baud_and_limits():
    # The limits in SI are the ones rig.h's comment states; each is the whole counts inside
    # it (floor), from the rig's own resolutions.
    assert constant("CART_COUNTS_PER_TRAVEL") == PARAMS.cart_encoder_pulses * PARAMS.quadrature
    assert constant("PENDULUM_COUNTS_PER_REV") == PARAMS.pivot_encoder_ppr * PARAMS.quadrature
    assert constant("PENDULUM_BOOT_COUNT") * PENDULUM == pytest.approx(math.pi)  # hanging
    assert constant("RAIL_STOP_COUNTS") == math.floor(0.14 / CART)
    assert constant("LOST_COUNTS") == math.floor(0.5 / PENDULUM)
    assert constant("ARM_COUNTS") == math.floor(0.1 / PENDULUM)
    assert constant("ARM_CART_COUNTS") == math.floor(0.1 / CART)
    assert PARAMS.travel / 2 > 0.14  # the stop comes before the end stop
    assert constant("PERIOD_CYCLES") == round(FREQUENCY * RIG.control_period)
    assert constant("PERIOD_US") == round(1e6 * RIG.control_period)
    assert constant("PERIOD_CYCLES") % 128 == 0  # Timer2 at clk/128 hits it exactly
    # U2X: the baud rate is F_CPU / (8 (UBRR + 1)), exactly the log's
    assert FREQUENCY / (8 * (constant("UART_UBRR") + 1)) == serial_log.BAUD
    # the longest line (every field at its widest) is on the wire for less than a period
    assert serial_log.wire_time(len(RIG.sensors)) < RIG.control_period
    # the excitation's cart gain in V/m, as rig.h states it (68 V/m)
    volts_per_metre = constant("EXCITE_CART_GAIN") * PARAMS.u_max / serial_log.INT16 / CART
    assert volts_per_metre == pytest.approx(68, abs=0.5)


@pytest.fixture(scope="module")
def lqr(toolchain):
    return firmware.build(RIG, design="lqr")


@pytest.fixture(scope="module")
def excite(toolchain):
    return firmware.build(RIG, mode="excite")


def _top_speeds() -> tuple[float, float]:
    # the cart's at 12 V against its back-EMF (the drive law's terminal velocity), m/s, and
    # the pendulum's falling from upright to hanging (½ m l² ω² = 2 m g l), rad/s
    from pendsim.rigs.cartpole.model import drive_constants

    c_u, c_v = drive_constants(PARAMS)
    return c_u * PARAMS.u_max / c_v, math.sqrt(4 * PARAMS.g / PARAMS.l)


@pytest.mark.slow
def test_every_edge_is_counted_at_twice_the_rigs_top_speeds_both_ways(lqr):
    # Both encoders at twice their top speeds at once, out and back, their edges kept 100
    # cycles clear of each sample's instant so that each sample's count is known exactly.
    v, w = (2 * s for s in _top_speeds())
    out = 0.05  # s each way: 8 cm of cart, 1 rad of pendulum (never within arming reach)
    period = constant("PERIOD_CYCLES")
    points = 16

    def counts(t: float) -> tuple[int, int]:
        s = t if t < out else max(2 * out - t, 0.0)
        return round(v * s / CART), constant("PENDULUM_BOOT_COUNT") + round(w * s / PENDULUM)

    expected = {}
    with firmware.bench(lqr) as bench:
        first = bench.run(2 * period)
        stream = bytearray(first.data)
        sample, seq = first.last + period, 2
        bench.run(sample - 100)
        begin = sample + 100
        for _ in range(round(2.4 * out / RIG.control_period)):
            span = [sample + 100 + round((period - 200) * m / points) for m in range(points + 1)]
            edges = []
            for i in range(2):  # held through the sample, then where the motion is
                targets = [(span[0], bench.counts[i])]
                targets += [(c, counts((c - begin) / FREQUENCY)[i]) for c in span[1:]]
                edges += bench.move(i, targets)
            got = bench.run(sample + period - 100, edges)
            stream += got.data
            expected[seq + 1] = tuple(bench.counts)  # what sample seq + 1 reads
            sample, seq = sample + period, seq + 1
        errors = bench.peek("encoder_errors")
        stream += bench.run(sample + period).data
    assert errors == 0
    log = serial_log.read_log(stream.splitlines(keepends=True), 2, period=RIG.control_period)
    read = {int(q): tuple(c) for q, c in zip(log.seq, log.counts.tolist(), strict=True)}
    assert {q: read[q] for q in expected} == expected
    assert max(c for c, _ in expected.values()) == round(v * out / CART)  # it went out
    assert expected[max(expected)] == (0, constant("PENDULUM_BOOT_COUNT"))  # and came back


@pytest.fixture(scope="module")
def balance(lqr):
    return firmware.run_bench(RIG, lqr, duration=4.0, start=START)


@pytest.mark.slow
def test_the_pins_give_the_input_the_log_says(balance):
    # Over a period that starts and ends with the same input, the PWM and direction pins'
    # average is that input: the logged u_q is the PWM's high time as a u_q, rounded (half a
    # u_q, 0.18 mV). simavr moves a timer's pin at the first instruction boundary after its
    # cycle, so each of the period's 20 pulses may be up to the longest instruction (5
    # cycles: a call or return with the 2560's 3-byte PC) long or short: at most 100 cycles
    # of the 16 000, 75 mV. Those errors cancel on average (both ends of a pulse are late
    # alike): over the periods, the mean is within 1 mV (about 7 of its standard errors).
    _, u_q = balance.samples()
    steady = np.flatnonzero(u_q[1:] == u_q[:-1]) + 1
    assert steady.size > 100
    error = balance.voltage[steady] - u_q[steady] * PARAMS.u_max / serial_log.INT16
    half = 0.5 * PARAMS.u_max / serial_log.INT16
    pulses = constant("PERIOD_CYCLES") // (constant("PWM_TOP") + 1)
    jitter = pulses * 5 / constant("PERIOD_CYCLES") * PARAMS.u_max
    assert np.max(np.abs(error)) <= half + jitter
    assert abs(np.mean(error)) <= 1e-3


def _pwm_bound(law) -> np.ndarray:
    # the most each state deviates when the only error is the input's rounding to the PWM's
    # levels, at most half a level, through the design's linearised loop (its ℓ1 norm)
    from pendsim.linearization import linearize_rig

    at = _equilibrium_name("cartpole", law)
    loop, _, n, _ = _loop_with_reading_error("cartpole", law, at)
    b_u = np.zeros((loop.shape[0], 1))
    b_u[:n] = linearize_rig(RIG, at=at, dt=law.dt).B
    return _l1_bound(loop, b_u, n, np.array([LEVEL / 2]))


@pytest.mark.slow
def test_a_balance_ends_where_pendsim_run_ends(balance):
    # The disturbance scenario's start, its last second (before the kick at 4 s). Both runs
    # sit in the limit cycle the encoders' counts allow; neither goes further than the other
    # by more than that band (1.5× the reading-error bound, as for the exported law on the
    # chip, tests/test_pil.py) plus what the PWM's rounding to 15 mV adds.
    from pendsim import scenarios

    law = designs_for("cartpole")["lqr"].law
    python = scenarios.run_scenario(RIG, "disturbance", duration=4.0)
    target = _operating_state("cartpole", law)
    at = _equilibrium_name("cartpole", law)
    band = 1.5 * quantisation_bound("cartpole", law, at=at) + _pwm_bound(law)
    late = balance.time >= 3.0
    chip = _worst(RIG, balance.states[late], target)
    reference = _worst(RIG, python.trajectory.states[python.trajectory["time"] >= 3.0], target)
    assert np.all(np.abs(chip - reference) <= band), (chip, reference, band)
    assert balance.stop == ""
    figures = balance.diagnostics
    assert figures["overruns"] == figures["encoder_errors"] == figures["dropped_lines"] == 0
    assert figures["worst_loop"] < constant("PERIOD_CYCLES")


@pytest.mark.slow
@pytest.mark.parametrize(
    ("kick", "stop", "encoder", "limit"),
    [
        (Disturbance("hinge", 0.3, -40.0, 0.01), "pendulum lost", 1, "LOST_COUNTS"),
        (Disturbance("slider", 0.3, 100.0, 0.1), "rail end", 0, "RAIL_STOP_COUNTS"),
    ],
    ids=["lost-pendulum", "rail-end"],
)
def test_a_safety_stop_turns_the_motor_off_at_the_first_sample_past_its_limit(
    lqr, kick, stop, encoder, limit
):
    # a kick the balance cannot take: towards −x the pendulum falls past 0.5 rad before the
    # cart runs out of rail; a push on the cart takes it past 0.14 m first
    run = firmware.run_bench(RIG, lqr, duration=1.0, start=START, disturbances=(kick,))
    assert run.stop == stop
    counts, _ = run.samples()
    k = round(run.stop_time() / RIG.control_period)
    beyond = np.abs(counts[:, encoder]) > constant(limit)
    assert k == int(np.argmax(beyond))  # the first sample past it
    assert kick.time < run.time[k]
    assert np.all(run.voltage[k + 1 :] == 0.0)  # from the next period on, nothing
    assert np.abs(run.voltage[k]) > 0  # the stop sample's period: until the stop is written


@pytest.mark.slow
def test_pendsim_record_reads_the_firmware_through_a_pseudo_terminal(excite, tmp_path):
    # The firmware's UART on a pty, as a USB serial port appears; pendsim record (the CLI)
    # reads it while the rig runs and writes exactly the samples the firmware sent.
    from pendsim.cli import main

    out = tmp_path / "rig.csv"
    status = {}

    def record(port: str) -> None:
        argv = ["record", "cartpole", "--port", port, "--out", str(out), "--duration", "0.3"]
        thread = threading.Thread(target=lambda: status.setdefault("code", main(argv)))
        thread.start()
        status["thread"] = thread

    run = firmware.run_bench(RIG, excite, duration=1.2, pty=True, on_port=record)
    status["thread"].join(timeout=30)
    assert status["code"] == 0
    recording = read_recording(RIG, out)
    assert len(recording.time) == 300
    log = run.log()
    rows = np.rint(recording.matrix() / np.array([CART, PENDULUM])).astype(int)  # counts
    recorded_u = np.rint(recording.u / PARAMS.u_max * serial_log.INT16).astype(int)  # u_q
    starts = [
        i
        for i in range(len(log.counts) - len(rows) + 1)
        if np.array_equal(log.counts[i : i + len(rows)], rows)
        and np.array_equal(log.u_q[i : i + len(rows)], recorded_u)
    ]
    assert starts  # a stretch of the firmware's own stream, sample for sample


@pytest.mark.slow
def test_the_bench_loop_recovers_the_bench_rig_and_rebuilds_the_firmware(toolchain, tmp_path):
    # scripts/bench_loop.py end to end. The fit's model is not the bench: it holds each input
    # over the 1 ms physics step from its sample plus one fitted delay, where the firmware's
    # input takes effect at a PWM period's start inside the step, through pins whose pulses
    # simavr times to the instruction; its intervals are the noise's, and say nothing of that.
    # So the estimates are held to 0.2 % of the bench rig's values (the documented ones are
    # 50 % and 5 % off), the cart's residual to 1.25× the readings' own error, and the delay
    # to what the firmware's timing allows: its readings 12.5 µs into the model's step (GUARD),
    # its worst latency to the PWM's register, and at most one PWM period more.
    script = load_script("bench_loop")
    assert script.main(["--out", str(tmp_path), "--duration", "2"]) == 0
    recording = read_recording(RIG, tmp_path / "excite" / "recording.csv")
    fit = identify.fit(RIG, recording, ["B", "l", "delay"])
    for name, truth in script.TRUTH.items():
        assert fit.estimate[name] == pytest.approx(truth, rel=0.002), name
    floor = fit.reading_floor["slider_encoder"]
    assert fit.residual_rms_fitted["slider_encoder"] <= 1.25 * floor
    bench = json.loads((tmp_path / "excite" / "bench.json").read_text(encoding="utf-8"))
    pwm_period = (constant("PWM_TOP") + 1) / FREQUENCY
    most = (firmware.GUARD + bench["worst_latency"]) / FREQUENCY + pwm_period
    assert 0 < fit.estimate["delay"] < most
    for name in ("documented", "fitted"):
        folder = tmp_path / f"firmware-{name}"
        hex_lines = (folder / "firmware.hex").read_text(encoding="ascii").splitlines()
        assert hex_lines[0].startswith(":")
        assert hex_lines[-1] == ":00000001FF"  # Intel HEX, and its end-of-file record
        summary = json.loads((folder / "firmware.json").read_text(encoding="utf-8"))
        target = avr.TARGETS[summary["target"]]
        assert 0 < summary["flash_bytes"] < target.flash
        assert 0 < summary["ram_bytes"] < target.ram
        assert {"main.c", "rig.h", "build.h"} <= {p.name for p in folder.iterdir()}
        trajectory = np.genfromtxt(folder / "trajectory.csv", delimiter=",", names=True)
        assert np.max(np.abs(trajectory["hinge"][trajectory["time"] >= 1.0])) < 0.05


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["double_cartpole", "--design", "lqr"], "rig must be one of: cartpole"),
        (["cartpole", "--design", "lqr", "--mode", "swing"], "--mode must be one of: balance"),
        (["cartpole"], "--design is needed with --mode balance"),
        (["cartpole", "--mode", "excite", "--design", "lqr"], "--design is not used"),
        (["cartpole", "--design", "lqr", "--scenario", "disturbance"], "need --simulate"),
        (["cartpole", "--design", "lqr", "--simulate"], "needs --scenario"),
        (["cartpole", "--design", "lqr", "--simulate", "--scenario", "nowhere"], "unknown"),
        (["cartpole", "--mode", "excite", "--simulate", "--scenario", "disturbance"], "not used"),
        (["cartpole", "--design", "lqr", "--duration", "-1"], "--duration"),
    ],
)
def test_pendsim_firmware_refuses_bad_input_in_one_line(capsys, tmp_path, argv, message):
    out = tmp_path / "never"
    error = cli_error(capsys, ["firmware", *argv, "--out", str(out)])
    assert message in error
    assert not out.exists()


def test_pendsim_firmware_refuses_a_law_with_no_fixed_point_form(capsys, tmp_path, toolchain):
    out = tmp_path / "never"
    error = cli_error(capsys, ["firmware", "cartpole", "--design", "swingup", "--out", str(out)])
    assert "does not export" in error
    assert not out.exists()


def test_pendsim_firmware_without_the_toolchain_names_the_packages(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(avr, "SIMAVR_HEADERS", tmp_path / "nowhere")
    out = tmp_path / "never"
    argv = ["firmware", "cartpole", "--design", "lqr", "--out", str(out)]
    assert f"apt-get install {avr.PACKAGES}" in cli_error(capsys, argv)
    assert not out.exists()

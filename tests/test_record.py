"""pendsim record: the firmware's serial log read back as a recording — every line's
arithmetic on the wire within its period, the log and a recording the same samples, a dropped,
garbled, torn or mistimed sample refused with its line and sample named, and a real serial
port (a pseudo-terminal, as a USB serial port appears) read into a CSV pendsim identify reads."""

from __future__ import annotations

import os
import threading
import time

import numpy as np
import pytest

from pendsim import recordings, rigs, serial_log
from pendsim.cli import main
from tests.conftest import cli_error

RIG = "cartpole"


def test_a_sample_line_fits_its_period_on_the_wire_for_every_rig():
    # 10 bits a byte at 1 Mbaud; the widest line: every field at its widest
    widest = serial_log.encode_line(65535, 2**32 - 1, [-(2**31)] * 2, -32767)
    assert len(widest) <= serial_log.line_bytes(2)
    for rig in rigs.RIGS.values():
        n = len(rig.sensors)
        assert serial_log.wire_time(n) == serial_log.line_bytes(n) * 10 / 1e6
        assert serial_log.wire_time(n) < rig.control_period, rig.name


def _log(recording, *, start_seq=65530, start_us=4_294_960_000) -> list[str]:
    # the lines the firmware would write for ``recording`` (its counts and u_q), the sequence
    # and the clock starting near their wrap
    rig = recording.rig
    steps = rig.encoder_resolutions()
    counts = np.column_stack([np.rint(recording.readings[s] / steps[s]) for s in rig.sensors])
    u_q = np.rint(recording.u / rig.Params().u_max * 32767).astype(int)
    period_us = round(rig.control_period * 1e6)
    return [
        serial_log.encode_line(start_seq + k, start_us + k * period_us, counts[k], u_q[k])
        for k in range(len(recording.time))
    ]


@pytest.fixture(scope="module")
def recording():
    rig = rigs.get(RIG)
    u = recordings.random_steps(0.3, rig.control_period, amplitude=3.0, seed=0)
    return recordings.synthetic_recording(RIG, rig.Params(), u, noise=0.5, seed=0)


def test_the_log_reads_back_as_the_recording_it_was_written_from(recording):
    # counts exactly (an encoder's reading is a whole count), the input to half its int16
    # step, the time from the first sample across the sequence's and the clock's wrap
    back = serial_log.parse(RIG, _log(recording))
    np.testing.assert_allclose(back.time, recording.time, rtol=0, atol=1e-9)
    np.testing.assert_allclose(back.matrix(), recording.matrix(), rtol=0, atol=1e-12)
    u_step = rigs.get(RIG).Params().u_max / 32767
    assert np.max(np.abs(back.u - recording.u)) <= u_step / 2 + 1e-12


def test_the_firmwares_messages_are_kept_and_are_not_samples(recording):
    # "# …" lines between samples: kept by line, not samples, not problems; read_port counts
    # samples (a message does not end a --duration early)
    lines = _log(recording)[:20]
    lines.insert(5, "# armed\n")
    lines.insert(12, "# stop: rail end; worst latency 2718 cycles\n")
    log = serial_log.read_log(lines, 2, period=rigs.get(RIG).control_period)
    assert log.messages == ((6, "armed"), (13, "stop: rail end; worst latency 2718 cycles"))
    assert log.line == (*range(1, 6), *range(7, 13), *range(14, 23))  # each sample's own
    assert not log.problems
    assert len(log.seq) == 20
    assert len(serial_log.parse(RIG, lines).time) == 20


@pytest.mark.parametrize(
    ("damage", "expected"),
    [
        ("drop", "line 11 (sample 5): dropped 1: 4; 1 problem(s) in all (1 dropped, 0 garbled)"),
        ("period", "line 11 (sample 4): wrong period: 1001 µs after sample 3; expected 1000"),
        ("torn", "line 12: garbled: torn (no end of line)"),
        ("checksum", "line 11: garbled: checksum"),
        ("repeat", "line 11 (sample 3): repeated: sample 3 again"),
    ],
)
def test_a_damaged_log_is_refused_naming_its_line_and_sample(recording, damage, expected):
    lines = _log(recording)[:12]
    if damage == "drop":
        del lines[10]
    elif damage == "period":
        seq, stamp, *rest = lines[10].split("*")[0].split(",")
        body = ",".join([seq, str(int(stamp) + 1), *rest])
        lines[10:] = [f"{body}*{serial_log.checksum(body)}\n"]  # and the log ends there
    elif damage == "torn":
        lines[11] = lines[11][:7]
    elif damage == "checksum":
        lines[10] = lines[10].replace(",", ";", 1)
    elif damage == "repeat":
        lines.insert(10, lines[9])
    with pytest.raises(ValueError, match="nothing is filled in") as error:
        serial_log.parse(RIG, lines)
    assert expected in str(error.value)


def test_pendsim_record_reads_a_serial_port_into_a_recording(tmp_path, recording, capsys):
    # a pseudo-terminal stands for the board's USB serial port; the "firmware" starts writing
    # once the port is open, a partial line first (as a port opened mid-stream sees)
    controller, port = os.openpty()
    lines = _log(recording)
    n = 200

    def firmware():
        time.sleep(0.5)
        os.write(controller, b"9,12,3*5a\n")  # the tail of a line the port came in on
        for k, line in enumerate(lines[: n + 5]):
            os.write(controller, line.encode("ascii"))
            if k == 50:
                os.write(controller, b"# armed\n")  # a message: not one of the n samples

    writer = threading.Thread(target=firmware)
    writer.start()
    out = tmp_path / "rec" / "bench.csv"
    try:
        argv = ["record", RIG, "--port", os.ttyname(port), "--out", str(out)]
        assert main([*argv, "--duration", str(n * rigs.get(RIG).control_period)]) == 0
    finally:
        writer.join()
        os.close(controller)
        os.close(port)
    printed = capsys.readouterr().out
    assert f"{n} samples" in printed
    assert "the firmware, line 52: armed" in printed
    back = recordings.read_recording(RIG, out)
    np.testing.assert_allclose(back.matrix(), recording.matrix()[:n], rtol=0, atol=1e-9)


def test_pendsim_record_refuses_a_port_that_is_not_there(capsys, tmp_path):
    out = tmp_path / "x.csv"
    argv = ["record", RIG, "--port", str(tmp_path / "ttyNONE"), "--out", str(out)]
    assert "--port" in cli_error(capsys, argv)
    assert "cannot be opened" in cli_error(capsys, argv)
    assert not out.exists()
    assert "--duration must be" in cli_error(capsys, [*argv, "--duration", "0"])

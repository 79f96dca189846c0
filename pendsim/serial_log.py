"""A rig's firmware log over its serial port, read back as a recording (``pendsim record``).

The firmware writes one line per control sample, in ASCII:

    <seq>,<time_us>,<count_0>,…,<count_{p-1}>,<u_q>*<xx>\\n

``seq`` counts samples modulo 65 536; ``time_us`` is the firmware's clock at the sample
(µs, modulo 2³²); each ``count_i`` is encoder i's count from the rig's zero, in the rig's
sensor order; ``u_q`` is the input it applied from that sample on, as the exported
fixed-point law returns it (±32 767 is ±the input limit); ``xx`` is the XOR of every byte
before the ``*``, two hex digits. A line starting with ``#`` is one of the firmware's messages
(``# armed``, ``# stop: rail end; …``): kept in :attr:`Log.messages`, not a sample. At
:data:`BAUD` a line of at most :func:`line_bytes` bytes (10 bits each, 8N1) takes less than
the rig's period on the wire (:func:`wire_time`).

Every sample's sequence and period are checked. A line that does not parse or whose checksum
is wrong is garbled; a sequence number that skips is a dropped sample; a clock that does not
advance by the period is a wrong period. None is filled in: :func:`parse` reports each, by
line and sample, and refuses the log if there is any.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from pendsim import rigs
from pendsim.errors import InputError
from pendsim.params import RigParams
from pendsim.recordings import Recording
from pendsim.rig import Rig

BAUD = 1_000_000  # the Mega's UART at 16 MHz with U2X and UBRR = 1: exactly 1 Mbaud
BITS_PER_BYTE = 10  # 8N1
SEQUENCE = 2**16
CLOCK = 2**32
INT16 = 32767
WIDEST = {"seq": 5, "time_us": 10, "count": 11, "u_q": 6}  # "65535", "4294967295", …


def line_bytes(n_counts: int) -> int:
    """The longest line for ``n_counts`` encoders: every field at its widest, the commas,
    ``*xx`` and the newline."""
    fields = WIDEST["seq"] + WIDEST["time_us"] + n_counts * WIDEST["count"] + WIDEST["u_q"]
    return fields + (n_counts + 2) + 3 + 1


def wire_time(n_counts: int, *, baud: int = BAUD) -> float:
    """Seconds the longest line takes on the wire."""
    return line_bytes(n_counts) * BITS_PER_BYTE / baud


def checksum(text: str) -> str:
    """The XOR of ``text``'s bytes, two hex digits."""
    value = 0
    for byte in text.encode("ascii"):
        value ^= byte
    return f"{value:02x}"


def encode_line(seq: int, time_us: int, counts, u_q: int) -> str:
    """One sample's line, as the firmware writes it."""
    body = ",".join(str(int(v)) for v in (seq % SEQUENCE, time_us % CLOCK, *counts, u_q))
    return f"{body}*{checksum(body)}\n"


@dataclass(frozen=True)
class Problem:
    """Something wrong with the log: where (its line, 1-based; the sample's sequence number
    where known) and what."""

    line: int
    seq: int | None
    what: str

    def text(self) -> str:
        """One line."""
        at = f"line {self.line}" + ("" if self.seq is None else f" (sample {self.seq})")
        return f"{at}: {self.what}"


@dataclass(frozen=True)
class Log:
    """What a log held: its samples (sequence, clock, counts, input) in order, and what was
    wrong with it."""

    seq: np.ndarray
    time_us: np.ndarray
    counts: np.ndarray  # (N, p)
    u_q: np.ndarray
    problems: tuple[Problem, ...]
    messages: tuple[tuple[int, str], ...] = ()  # (line, text without the "# ")
    line: tuple[int, ...] = ()  # each sample's line (1-based, messages counted)

    @property
    def dropped(self) -> int:
        """Samples whose lines never came."""
        return sum(p.what.startswith("dropped") for p in self.problems)

    @property
    def garbled(self) -> int:
        """Lines that did not parse or failed their checksum."""
        return sum(p.what.startswith("garbled") for p in self.problems)


def read_log(lines: Iterable[str | bytes], n_counts: int, *, period: float) -> Log:
    """Every line parsed and checked (``period`` s between samples)."""
    period_us = round(period * 1e6)
    rows: list[tuple[int, int, list[int], int]] = []
    numbers: list[int] = []
    problems: list[Problem] = []
    messages: list[tuple[int, str]] = []
    for number, raw in enumerate(lines, start=1):
        line = raw.decode("ascii", errors="replace") if isinstance(raw, (bytes, bytearray)) else raw
        if line.startswith("#") and line.endswith("\n"):
            messages.append((number, line[1:].strip()))
            continue
        parsed = _parse_line(line, n_counts)
        if isinstance(parsed, str):
            problems.append(Problem(number, None, f"garbled: {parsed}"))
            continue
        seq, time_us, counts, u_q = parsed
        if rows:
            last_seq, last_time = rows[-1][0], rows[-1][1]
            step = (seq - last_seq) % SEQUENCE
            if step == 0:
                problems.append(Problem(number, seq, f"repeated: sample {seq} again"))
                continue
            if step > 1:
                missing = ", ".join(str((last_seq + i) % SEQUENCE) for i in range(1, step))
                problems.append(Problem(number, seq, f"dropped {step - 1}: {missing}"))
            elapsed = (time_us - last_time) % CLOCK
            if elapsed != step * period_us:
                problems.append(
                    Problem(
                        number,
                        seq,
                        f"wrong period: {elapsed} µs after sample {last_seq}; "
                        f"expected {step * period_us}",
                    )
                )
        rows.append((seq, time_us, counts, u_q))
        numbers.append(number)
    if not rows:
        empty = np.zeros(0)
        return Log(empty, empty, np.zeros((0, n_counts)), empty, tuple(problems), tuple(messages))
    return Log(
        seq=np.array([r[0] for r in rows]),
        time_us=np.array([r[1] for r in rows]),
        counts=np.array([r[2] for r in rows], dtype=np.int64),
        u_q=np.array([r[3] for r in rows]),
        problems=tuple(problems),
        messages=tuple(messages),
        line=tuple(numbers),
    )


def _parse_line(line: str, n_counts: int) -> tuple[int, int, list[int], int] | str:
    # the fields of a good line, or what is wrong with it
    if not line.endswith("\n"):
        return "torn (no end of line)"
    body, star, given = line.rstrip("\r\n").partition("*")
    if not star:
        return "no checksum"
    if given.lower() != checksum(body):
        return f"checksum {given!r}, expected {checksum(body)!r}"
    fields = body.split(",")
    if len(fields) != n_counts + 3:
        return f"{len(fields)} fields, expected {n_counts + 3}"
    try:
        values = [int(f) for f in fields]
    except ValueError:
        return "a field is not an integer"
    seq, time_us, *counts, u_q = values
    if not 0 <= seq < SEQUENCE or not 0 <= time_us < CLOCK or abs(u_q) > INT16:
        return "a field out of its range"
    return seq, time_us, counts, u_q


def read_port(port: str, samples: int, *, baud: int = BAUD, period: float) -> list[bytes]:
    """The lines of ``samples`` samples from the serial port ``port`` (pyserial), with the
    firmware's ``#`` messages among them, the first partial line dropped (the port may open
    mid-line); fewer if the port goes quiet for a second or ends. ``InputError`` if it cannot
    be opened."""
    import serial

    try:
        connection = serial.Serial(port, baudrate=baud, timeout=max(1.0, 10 * period))
    except (serial.SerialException, OSError) as error:
        raise InputError(f"--port {port!r} cannot be opened: {error}") from None
    lines: list[bytes] = []
    with connection:
        connection.reset_input_buffer()
        connection.readline()  # whatever was mid-line when the port opened
        read = 0
        while read < samples:
            line = connection.readline()
            if not line:
                break
            lines.append(line)
            read += not line.startswith(b"#")
    return lines


def parse(
    rig: str | Rig,
    lines: Iterable[str | bytes],
    *,
    params: RigParams | None = None,
    name: str = "--port",
) -> Recording:
    """The log as a recording of ``rig`` with ``params`` (time from the first sample, each
    encoder's count times its resolution, the input in the rig's unit); ``InputError`` naming
    the first problem and how many of each kind there were if the log is not clean."""
    rig = rigs.get(rig)
    params = rig.Params() if params is None else params
    log = read_log(lines, len(rig.sensors), period=rig.control_period)
    if log.problems:
        first = log.problems[0]
        raise InputError(
            f"{name}: {first.text()}; {len(log.problems)} problem(s) in all ({log.dropped} "
            f"dropped, {log.garbled} garbled); nothing is filled in, nothing written"
        )
    if len(log.seq) < 2:
        raise InputError(f"{name}: {len(log.seq)} sample(s); a recording needs at least two")
    steps = rig.encoder_resolutions(params)
    time = (log.time_us - log.time_us[0]) % CLOCK / 1e6
    readings = {s: log.counts[:, i] * steps[s] for i, s in enumerate(rig.sensors)}
    return Recording(rig, time, readings, log.u_q * params.u_max / INT16)


__all__ = [
    "BAUD",
    "Log",
    "Problem",
    "checksum",
    "encode_line",
    "line_bytes",
    "parse",
    "read_log",
    "read_port",
    "wire_time",
]

"""A firmware on its rig's pins in simavr: the harness (``harness.c``) driven from Python.

:class:`Bench` runs a firmware with its encoder inputs driven by scheduled quadrature edges
(:meth:`Bench.move`: channel A leads B counting up), an H-bridge on its PWM and direction
outputs (each run's high cycles at +supply and −supply), a sample strobe watched, its UART's
bytes collected (and, with ``pty``, on a pseudo-terminal), and its variables and registers
readable (:meth:`Bench.peek`). :class:`Wiring` says which pins are which.
"""

from __future__ import annotations

import subprocess
from collections.abc import Sequence
from dataclasses import dataclass

from pendsim import avr

QUADRATURE = ((0, 0), (1, 0), (1, 1), (0, 1))  # (A, B) at count n mod 4
MIN_SPACING = 100  # cycles: two edges of one encoder closer than this are refused (its ISR)


@dataclass(frozen=True, kw_only=True)
class Wiring:
    """A firmware's pins as the harness names them ("D0": port D, bit 0): each encoder's
    channels (A, B) and name, its count at power-up, the motor's PWM and direction outputs,
    the sample strobe, and the control period in cycles."""

    encoders: tuple[tuple[str, str], ...]
    names: tuple[str, ...]
    boot: tuple[int, ...]
    pwm: str
    direction: str
    strobe: str
    period: int


@dataclass
class Window:
    """What one run of the AVR gave: the motor's high cycles at +supply and −supply, the
    sample pin's changes and the cycle of the last, and the UART's bytes."""

    plus: int = 0
    minus: int = 0
    changes: int = 0
    last: int = 0
    data: bytes = b""


class Bench:
    """A firmware running in simavr, its encoder pins driven and its motor pins read (a
    context manager). With ``pty``, its UART also goes to a pseudo-terminal (:attr:`port`)."""

    def __init__(
        self,
        firmware: avr.Firmware,
        wiring: Wiring,
        symbols: dict[str, int],
        *,
        pty: bool = False,
    ) -> None:
        self.wiring = wiring
        self.symbols = symbols
        self.pins = list(wiring.encoders)
        self.counts = list(wiring.boot)
        self.period = wiring.period
        target = firmware.target
        self._process = subprocess.Popen(
            [str(avr.harness()), target.name, str(target.frequency), str(firmware.elf)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        self.cycle = 0
        self.port: str | None = None
        self._send(f"uart {'pty' if pty else 'bulk'}\n")
        self._send(f"driver {wiring.pwm} {wiring.direction}\nwatch {wiring.strobe}\n")
        if pty:
            assert self._process.stdout is not None
            self._process.stdin.flush()  # type: ignore[union-attr]
            self.port = self._process.stdout.readline().split()[1]

    def __enter__(self) -> Bench:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """End the harness."""
        assert self._process.stdin is not None
        if self._process.poll() is None:
            try:
                self._send("quit\n")
                self._process.stdin.flush()
            except BrokenPipeError:
                pass
            self._process.wait(timeout=30)
        self._process.stdin.close()
        self._process.stdout.close()  # type: ignore[union-attr]

    def _send(self, text: str) -> None:
        assert self._process.stdin is not None
        self._process.stdin.write(text)

    def move(self, encoder: int, targets: Sequence[tuple[int, int]]) -> list[tuple[int, str]]:
        """Edges that take ``encoder``'s count to each ``(cycle, count)`` in turn, spread
        evenly since the one before (the first from now); its count follows."""
        edges: list[tuple[int, str]] = []
        since = self.cycle
        a_pin, b_pin = self.pins[encoder]
        for cycle, target in targets:
            n = self.counts[encoder]
            steps = int(target) - n
            if steps:
                spacing = (cycle - since) / abs(steps)
                if spacing < MIN_SPACING:
                    raise RuntimeError(
                        f"encoder {self.wiring.names[encoder]} moved {abs(steps)} counts in "
                        f"{cycle - since} cycles: faster than one edge per {MIN_SPACING}"
                    )
                direction = 1 if steps > 0 else -1
                for j in range(abs(steps)):
                    before, after = QUADRATURE[n % 4], QUADRATURE[(n + direction) % 4]
                    pin, level = (a_pin, after[0]) if before[0] != after[0] else (b_pin, after[1])
                    edges.append((round(since + (j + 1) * spacing), f"{pin}{level}"))
                    n += direction
                self.counts[encoder] = n
            since = cycle
        return edges

    def run(self, until: int, edges: Sequence[tuple[int, str]] = ()) -> Window:
        """Schedule ``edges`` (cycle, pin and level) and run the AVR to cycle ``until``."""
        assert self._process.stdout is not None
        ordered = sorted(edges)  # the harness takes them in time order
        for start in range(0, len(ordered), 200):
            chunk = ordered[start : start + 200]
            self._send("edges " + " ".join(f"{c} {p}" for c, p in chunk) + "\n")
        self._send(f"run {int(until)}\n")
        self._process.stdin.flush()  # type: ignore[union-attr]
        window = Window()
        for line in self._process.stdout:
            kind, *rest = line.split()
            if kind == "m":
                window.plus, window.minus = int(rest[0]), int(rest[1])
            elif kind == "w":
                window.changes, window.last = int(rest[0]), int(rest[1])
            elif kind == "u":
                window.data = bytes.fromhex(rest[0]) if rest else b""
            elif kind == "t":
                self.cycle = int(rest[0])
                if rest[1] != "running":  # crashed, or asleep with its interrupts off
                    raise RuntimeError(f"the firmware {rest[1]} in simavr at cycle {self.cycle}")
                return window
        raise RuntimeError("the simavr harness ended")

    def peek(self, name: str, size: int = 2) -> int:
        """The firmware's variable ``name`` (unsigned, little-endian)."""
        return self.peek_address(self.symbols[name], size)

    def peek_address(self, address: int, size: int = 1) -> int:
        """``size`` bytes of data memory from ``address`` (unsigned, little-endian): a
        variable, or an I/O register at its data-space address (PORTB at 0x25)."""
        assert self._process.stdout is not None
        self._send(f"peek {address} {size}\n")
        self._process.stdin.flush()  # type: ignore[union-attr]
        return int.from_bytes(bytes.fromhex(self._process.stdout.readline().split()[1]), "little")


__all__ = ["MIN_SPACING", "QUADRATURE", "Bench", "Window", "Wiring"]

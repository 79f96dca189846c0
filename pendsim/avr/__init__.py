"""An exported law on the rig's own processor, in simavr: the AVR toolchain found, the firmware
(``firmware.c`` around the law) built with ``avr-gcc -Os``, and the simulated AVR driven
through its UART by ``harness.c`` (on libsimavr, built here with ``cc``).

Every sample is one frame each way over UART0 at :data:`BAUD` (see ``firmware.c``); each byte
the AVR sends comes back with the CPU cycle at which it wrote it, so a reply's arrival is
exact to the cycle: the step's own cycles (Timer1 at clk/1, which simavr counts exactly) plus
the reply's bytes at the baud rate.

A whole firmware on its rig's pins (encoder edges in, PWM and direction out) is driven by
:mod:`pendsim.avr.pins`, on the same harness.

Needs the Debian packages of :data:`PACKAGES`; :func:`require_toolchain` says so in one line.
"""

from __future__ import annotations

import atexit
import functools
import os
import shutil
import struct
import subprocess
import tempfile
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from pendsim.errors import InputError

HERE = Path(__file__).resolve().parent
PACKAGES = "gcc-avr avr-libc binutils-avr simavr libsimavr-dev libelf-dev"
BAUD = 1_000_000  # UART0 with U2X and UBRR0 = 1 at 16 MHz: exactly 1 Mbaud
BITS_PER_BYTE = 10  # 8N1: a start bit, eight data bits, a stop bit
SIMAVR_HEADERS = Path("/usr/include/simavr")
START, END, REPLY = 0xA5, 0xE5, 0x5A  # the frames' first bytes (firmware.c)
DATA_SPACE = 0x800000  # where avr-gcc's ELF puts data memory
BOOT = 10_000  # cycles the firmware is given to start (avr-libc's start-up and main's set-up)


@dataclass(frozen=True, kw_only=True)
class Target:
    """A processor a law is built for: its simavr/avr-gcc name, clock and memories."""

    name: str
    board: str
    frequency: int  # Hz
    flash: int  # bytes
    ram: int  # bytes

    @property
    def cycles_per_byte(self) -> int:
        """CPU cycles one UART byte takes at :data:`BAUD`."""
        return self.frequency * BITS_PER_BYTE // BAUD


TARGETS = {
    "atmega2560": Target(
        name="atmega2560", board="Arduino Mega 2560", frequency=16_000_000, flash=262_144, ram=8192
    ),
    "atmega328p": Target(
        name="atmega328p", board="Arduino Uno", frequency=16_000_000, flash=32_768, ram=2048
    ),
}


def target(name: str, *, argument: str = "target") -> Target:
    """The :class:`Target` called ``name``; ``InputError`` naming the allowed ones."""
    if name not in TARGETS:
        raise InputError(f"{argument} must be one of: {', '.join(TARGETS)}; got {name!r}")
    return TARGETS[name]


def require_toolchain() -> None:
    """Nothing if avr-gcc, avr-size, avr-nm, avr-objcopy, cc and simavr's headers are here;
    otherwise one line naming the Debian packages."""
    tools = ("avr-gcc", "avr-size", "avr-nm", "avr-objcopy", "cc")
    missing = [tool for tool in tools if shutil.which(tool) is None]
    if not (SIMAVR_HEADERS / "sim_avr.h").is_file():
        missing.append(str(SIMAVR_HEADERS / "sim_avr.h"))
    if missing:
        raise InputError(
            f"the AVR toolchain is missing ({', '.join(missing)}): apt-get install {PACKAGES}"
        )


@functools.cache
def _scratch() -> Path:
    # this process's build directory, removed at exit by the process that made it
    directory, owner = Path(tempfile.mkdtemp(prefix="pendsim-avr-")), os.getpid()

    def remove() -> None:
        if os.getpid() == owner:
            shutil.rmtree(directory, ignore_errors=True)

    atexit.register(remove)
    return directory


def _run(command: Sequence[str], what: str) -> str:
    done = subprocess.run(list(command), capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"{what} failed: {(done.stderr or done.stdout).strip()}")
    return done.stdout


@functools.cache
def harness() -> Path:
    """The harness binary, built once per process (``cc -O2``, linked to libsimavr)."""
    require_toolchain()
    binary = _scratch() / "pendsim-simavr"
    command = ["cc", "-O2", "-Wall", "-Wextra", "-Werror", f"-I{SIMAVR_HEADERS}"]
    command += ["-o", str(binary), str(HERE / "harness.c"), "-lsimavr", "-lelf"]
    _run(command, "building the simavr harness")
    return binary


@dataclass(frozen=True, kw_only=True)
class Firmware:
    """A built firmware: its ELF, its target, and what it takes of flash and RAM (bytes;
    ``avr-size``: flash = .text + .data, RAM = .data + .bss, the stack not counted)."""

    elf: Path
    target: Target
    flash: int
    ram: int


def build_firmware(
    sources: dict[str, str], glue: str, target: Target, *, optimise: str = "-Os"
) -> Firmware:
    """``firmware.c`` with ``glue`` (its ``glue.h``) and the law's ``sources`` (file name →
    text; the ``.c`` files are compiled), built for ``target`` with warnings as errors."""
    require_toolchain()
    folder = Path(tempfile.mkdtemp(prefix="fw-", dir=_scratch()))
    for name, text in {**sources, "glue.h": glue}.items():
        (folder / name).write_text(text, encoding="utf-8")
    c_files = [HERE / "firmware.c", *(folder / name for name in sources if name.endswith(".c"))]
    return compile_firmware(c_files, [folder], target, folder / "firmware.elf", optimise=optimise)


def compile_firmware(
    c_files: Sequence[Path],
    include: Sequence[Path],
    target: Target,
    elf: Path,
    *,
    optimise: str = "-Os",
) -> Firmware:
    """``c_files`` compiled and linked into ``elf`` for ``target`` (avr-gcc, C99 with GNU
    extensions, warnings as errors, ``include`` searched for headers); its sizes."""
    require_toolchain()
    command = ["avr-gcc", f"-mmcu={target.name}", f"-DF_CPU={target.frequency}UL", optimise]
    command += ["-std=gnu99", "-Wall", "-Wextra", "-Werror"]
    command += [f"-I{folder}" for folder in include] + ["-o", str(elf)]
    command += [str(path) for path in c_files]
    _run(command, f"avr-gcc for the {target.name}")
    sizes = _run(["avr-size", "-A", str(elf)], "avr-size")
    section = {}
    for line in sizes.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            section[parts[0]] = int(parts[1])
    code, data, bss = (section.get(s, 0) for s in (".text", ".data", ".bss"))
    return Firmware(elf=elf, target=target, flash=code + data, ram=data + bss)


def symbols(elf: Path) -> dict[str, int]:
    """The data-memory address of each of the firmware's variables (``avr-nm``: its ELF
    address less 0x800000, as simavr's data space counts)."""
    listing = _run(["avr-nm", str(elf)], "avr-nm")
    found = {}
    for line in listing.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1] in "bBdD" and int(parts[0], 16) >= DATA_SPACE:
            found[parts[2]] = int(parts[0], 16) - DATA_SPACE
    return found


def scratch(prefix: str) -> Path:
    """A new folder in this process's build directory (removed at exit)."""
    return Path(tempfile.mkdtemp(prefix=prefix, dir=_scratch()))


def run_tool(command: Sequence[str], what: str) -> str:
    """A toolchain command's output; ``RuntimeError`` with its message if it fails."""
    return _run(command, what)


@dataclass(frozen=True)
class Reply:
    """What the firmware answered to one frame: the law's returned input (its C bytes), the
    step's CPU cycles, and the cycle at which the reply's last byte had left the UART."""

    output: bytes
    cycles: int
    arrival: int


class Board:
    """A running simulated AVR with its firmware (a context manager: leaving it ends the
    firmware's run and the harness)."""

    def __init__(self, firmware: Firmware, output_bytes: int) -> None:
        self.firmware = firmware
        self.output_bytes = output_bytes
        self.cycle = 0
        self.state = "running"
        self._pending: list[tuple[int, int]] = []  # (cycle, byte) not yet part of a reply
        self._process = subprocess.Popen(
            [
                str(harness()),
                firmware.target.name,
                str(firmware.target.frequency),
                str(firmware.elf),
            ],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        self.run(BOOT)  # the firmware sets up its UART before the first frame

    def __enter__(self) -> Board:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """End the firmware's run and the harness."""
        assert self._process.stdin is not None
        assert self._process.stdout is not None
        if self._process.poll() is None:
            try:
                self._process.stdin.write(f"send {END:02x}\nquit\n")
                self._process.stdin.flush()
            except BrokenPipeError:
                pass
            self._process.wait(timeout=30)
        self._process.stdin.close()
        self._process.stdout.close()

    def send(self, payload: bytes) -> None:
        """A frame (:data:`START`, then ``payload``) into the AVR's UART, from now."""
        assert self._process.stdin is not None
        self._process.stdin.write(f"send {bytes([START, *payload]).hex()}\n")

    def run(self, until: int, *, replies: int | None = None) -> list[Reply]:
        """Run the AVR to cycle ``until`` (or until it has written ``replies`` more replies'
        bytes); the replies it completed meanwhile (a reply is complete once its last byte
        has left the UART)."""
        assert self._process.stdin is not None
        assert self._process.stdout is not None
        if replies is None:
            self._process.stdin.write(f"run {int(until)}\n")
        else:
            wanted = replies * self.reply_bytes - len(self._pending)
            self._process.stdin.write(f"wait {max(wanted, 0)} {int(until)}\n")
        self._process.stdin.flush()
        for line in self._process.stdout:
            kind, cycle, rest, *_ = line.split()  # "t CYCLE STATE PC" or "o CYCLE BYTE"
            if kind == "t":
                self.cycle, self.state = int(cycle), rest
                break
            self._pending.append((int(cycle), int(rest)))
        if self.state == "crashed":
            raise RuntimeError(f"the firmware crashed in simavr at cycle {self.cycle}")
        return list(self._replies())

    @property
    def reply_bytes(self) -> int:
        """Bytes of one reply: its first byte, the input, the cycles."""
        return 1 + self.output_bytes + 4

    def _replies(self) -> Iterator[Reply]:
        size = self.reply_bytes
        while len(self._pending) >= size:
            frame = self._pending[:size]
            if frame[0][1] != REPLY:
                raise RuntimeError(f"the firmware's reply starts with {frame[0][1]:#04x}")
            last = frame[-1][0] + self.firmware.target.cycles_per_byte
            if last > self.cycle:  # its last byte is still on the wire
                return
            del self._pending[:size]
            raw = bytes(b for _, b in frame)
            (cycles,) = struct.unpack("<I", raw[1 + self.output_bytes :])
            yield Reply(output=raw[1 : 1 + self.output_bytes], cycles=cycles, arrival=last)


def replay(firmware: Firmware, frames: Sequence[bytes], output_bytes: int) -> list[Reply]:
    """Each frame sent once the reply to the one before it is complete; the replies."""
    replies: list[Reply] = []
    budget = 200 * firmware.target.frequency // 1000  # 200 ms for one step: a hung firmware
    with Board(firmware, output_bytes) as avr:
        for frame in frames:
            avr.send(frame)
            got = avr.run(avr.cycle + budget, replies=1)
            got += avr.run(avr.cycle + firmware.target.cycles_per_byte)  # its last byte
            if len(got) != 1:
                raise RuntimeError(f"no reply from the firmware by cycle {avr.cycle}")
            replies.extend(got)
    return replies


__all__ = [
    "BAUD",
    "PACKAGES",
    "TARGETS",
    "Board",
    "Firmware",
    "Reply",
    "Target",
    "build_firmware",
    "compile_firmware",
    "harness",
    "replay",
    "require_toolchain",
    "run_tool",
    "scratch",
    "symbols",
    "target",
]

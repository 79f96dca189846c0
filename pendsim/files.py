"""Files written whole or not at all, and CSV tables read with one-line errors. A leaf
module: the standard library and pendsim's ``InputError`` only.

Every file pendsim writes goes to a temporary name in its directory first and is renamed onto
its target when complete, so an interrupted or failing writer leaves the old file (if any)
and no partial one.
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from controllers.exceptions import InputError


def prepare_directory(directory: str | os.PathLike, *, name: str = "directory") -> Path:
    """Create ``directory`` if needed and check it can be written.

    Raises:
        InputError: naming the argument ``name`` when it cannot be created or written.
    """
    path = Path(directory)
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".pendsim-probe-"):
            pass
    except OSError as error:
        raise InputError(f"{name} {str(path)!r} cannot be written: {error.strerror}") from None
    return path


@contextlib.contextmanager
def output_directory(directory: str | os.PathLike, *, name: str = "directory") -> Iterator[Path]:
    """:func:`prepare_directory`, for a body that writes into it: if the body fails, the
    folders this call made are removed again as long as they are still empty, so a command
    refused halfway (a plan that cannot be found, say) leaves nothing behind."""
    path = Path(directory)
    made = [p for p in (path, *path.parents) if not p.exists()]  # deepest first
    prepared = prepare_directory(path, name=name)
    try:
        yield prepared
    except BaseException:
        for folder in made:
            try:
                folder.rmdir()  # only an empty folder goes
            except OSError:
                break
        raise


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; rename it onto ``target`` on success, delete
    it if the body raises."""
    target = Path(target)
    handle, name = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.name}.", suffix=target.suffix
    )
    os.close(handle)
    temporary = Path(name)
    try:
        yield temporary
        # mkstemp makes the file private (0600); give it the mode a plain open() would
        umask = os.umask(0)
        os.umask(umask)
        temporary.chmod(0o666 & ~umask)
        os.replace(temporary, target)
    finally:
        temporary.unlink(missing_ok=True)


def write_text(target: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``target`` atomically."""
    with atomic_path(target) as temporary:
        temporary.write_text(text, encoding="utf-8")
    return Path(target)


def write_bytes(target: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``target`` atomically."""
    with atomic_path(target) as temporary:
        temporary.write_bytes(data)
    return Path(target)


@dataclass(frozen=True)
class Table:
    """A CSV file's header, its numbers row by row, and each row's line in the file
    (``lines[0]`` the header's; counted from 1, comments and blank lines included)."""

    header: list[str]
    values: list[list[float]]
    lines: list[int]


def read_table(path: str | os.PathLike, *, name: str) -> Table:
    """A CSV file of numbers under one header line; lines starting with ``#`` and blank lines
    are skipped.

    Raises:
        InputError: one line naming the argument ``name``, the file and, where it is one
            line's fault, that line: unreadable, empty, a row with more or fewer values than
            the header, a value that is not a number, or NaN or infinite.
    """
    where = f"{name} {str(path)!r}"
    try:
        with open(path, encoding="utf-8") as handle:
            numbered = [(i + 1, line.rstrip("\n")) for i, line in enumerate(handle)]
    except (OSError, UnicodeDecodeError) as error:
        reason = getattr(error, "strerror", None) or str(error)
        raise InputError(f"{where} cannot be read: {reason}") from None
    kept = [(i, line) for i, line in numbered if line.strip() and not line.startswith("#")]
    if not kept:
        raise InputError(f"{where} is empty: no header line")
    header = [h.strip() for h in kept[0][1].split(",")]
    values = []
    for row, line in kept[1:]:
        cells = line.split(",")
        if len(cells) != len(header):
            raise InputError(
                f"{where} row {row}: {len(cells)} values; the header has {len(header)}"
            )
        try:
            numbers = [float(c) for c in cells]
        except ValueError:
            raise InputError(f"{where} row {row}: not a number in {line!r}") from None
        bad = [h for h, v in zip(header, numbers, strict=True) if not math.isfinite(v)]
        if bad:
            raise InputError(f"{where} row {row}: {', '.join(bad)} is NaN or infinite")
        values.append(numbers)
    return Table(header=header, values=values, lines=[i for i, _ in kept])

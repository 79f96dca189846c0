"""The on-disk cache of compiled collocation problems.

A problem on a rig's family (its parameters an input, :class:`pendsim.collocation.Family`)
serves every parameter set, so it is compiled once on a machine and kept: its NLP's functions
(the constraints, their Jacobian, the Lagrangian's Hessian) as C, built into a shared
library. A later process loads the library in under a tenth of a second instead of compiling
it again (seconds). This is what lets a lone ``pendsim plan --param`` — one process, one warm plan —
solve compiled.

Where: the directory ``$PENDSIM_CACHE`` (where set and not empty), else
``$XDG_CACHE_HOME/pendsim``, else ``~/.cache/pendsim``; ``PENDSIM_CACHE=off`` keeps no
cache. An entry is named by a hash of
everything its library depends on (casadi's version, the compiler and its flags, the
source of :mod:`pendsim.collocation`, the twin's expressions and the problem's shape), so a
changed twin, problem or compiler never loads a stale one. An entry is written whole or not
at all (built in a directory of its own, then renamed); one that cannot be loaded (a
truncated file) is built again and replaced. A cache that cannot be written (read-only,
full) costs only the time: the library is built, loaded and not kept. Each build removes what
no entry uses any more: every entry not loaded for :data:`UNUSED_DAYS` days (those a changed
pendsim or casadi left behind) and the files of a build killed half-way.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import struct
import subprocess
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

CACHE_ENV = "PENDSIM_CACHE"
OFF = "off"
UNUSED_DAYS = 30  # an entry not loaded for this long is removed by the next build
SUFFIX = ".so"  # an entry: a shared library
# what an entry was: a shared library, or (before) casadi's serialisation, its machine code
# in a directory named after it
ENTRIES = (SUFFIX, ".casadi")


def directory() -> Path | None:
    """The cache's directory (not necessarily there yet), or None where it is off."""
    value = os.environ.get(CACHE_ENV, "").strip()
    if value:  # (set but empty: as if unset)
        return None if value.lower() == OFF else Path(value).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "pendsim"


def key(*parts: object) -> str:
    """The entry's name: a hash of ``parts`` (strings, or anything whose ``repr`` is exact)."""
    digest = hashlib.sha256()
    for part in parts:
        text = part if isinstance(part, str) else repr(part)
        digest.update(text.encode())
        digest.update(b"\0")
    return digest.hexdigest()[:32]


def cached(
    name: str,
    generate: Callable[[Path], Path],
    load: Callable[[str], Any],
    compiler: dict,
) -> tuple[Any, bool]:
    """``load(library)`` of entry ``name`` (a shared library) and whether it came from the
    cache: loaded where it is there; else ``generate(directory)`` writes the entry's C source
    into a directory of this build's own (its path returned), ``compiler`` (``{"compiler":
    path, "flags": [...]}``, as :func:`pendsim.collocation.compiled_options` names them)
    builds it, and it is put in the cache and loaded from there. Where the cache is off or
    cannot be written, the library is built all the same, loaded, and not kept."""
    root = directory()
    entry = None if root is None else root / f"{name}{SUFFIX}"
    if entry is not None and entry.is_file() and whole(entry):
        try:
            made = load(str(entry))
        except RuntimeError:  # cut short, or not a library of this machine: built again
            pass
        else:
            with contextlib.suppress(OSError):
                os.utime(entry)  # its last use, for pruning
            return made, True
    work = None
    if root is not None:
        try:
            root.mkdir(parents=True, exist_ok=True)
            work = Path(tempfile.mkdtemp(prefix=f".{name}-", dir=root))  # this build's files
        except OSError:
            entry = None
    if work is None:
        work = Path(tempfile.mkdtemp(prefix="pendsim-build-"))
    try:
        source = generate(work)
        library = work / f"{name}{SUFFIX}"
        command = [compiler["compiler"], "-fPIC", "-shared", *compiler["flags"]]
        built = subprocess.run(
            [*command, str(source), "-o", str(library), "-lm"], capture_output=True, text=True
        )
        if built.returncode != 0:
            raise RuntimeError(f"{' '.join(command)} failed on {source.name}:\n{built.stderr}")
        if entry is not None:
            try:
                os.replace(library, entry)  # whole or not at all (one filesystem)
            except OSError:
                pass
            else:
                library = entry
                _prune(entry)
        return load(str(library)), False
    finally:
        shutil.rmtree(work, ignore_errors=True)  # (a loaded library needs no file)


def whole(library: Path) -> bool:
    """Whether ``library`` is whole, as far as its header tells: an ELF file (Linux's) as long
    as its section table's end (what a linker writes last). Mapping a library cut short
    kills the process (SIGBUS) rather than failing to load; a file in another format is left
    to the loader."""
    try:
        with open(library, "rb") as handle:
            header = handle.read(64)
        size = library.stat().st_size
    except OSError:
        return False
    if header[:4] != b"\x7fELF":
        return True
    if len(header) < 64:
        return False
    order = "<" if header[5:6] == b"\x01" else ">"
    # the section table's offset, and its entries' size and count (ELF64, else ELF32)
    wide = header[4:5] == b"\x02"
    (table,) = struct.unpack_from(order + ("Q" if wide else "I"), header, 0x28 if wide else 0x20)
    entry, count = struct.unpack_from(order + "HH", header, 0x3A if wide else 0x2E)
    return size >= table + entry * count


def _prune(kept: Path) -> None:
    # every entry unused for UNUSED_DAYS (with an older pendsim's machine code of it), and
    # a build's files an hour old (a build killed half-way; not another one under way)
    now = time.time()
    unused = now - UNUSED_DAYS * 86400.0
    stale = set()
    for path in kept.parent.iterdir():
        if path.suffix in ENTRIES and path != kept and path.is_file() and _mtime(path) < unused:
            stale.add(path.stem)
            path.unlink(missing_ok=True)
    for path in kept.parent.iterdir():
        owner = path.name.lstrip(".").split("-")[0].split(".")[0]
        building = path.name.startswith(".")
        if owner in stale or (building and _mtime(path) < now - 3600.0):
            if path.is_dir():
                shutil.rmtree(path, ignore_errors=True)
            else:
                path.unlink(missing_ok=True)


def _mtime(path: Path) -> float:
    try:
        return path.stat().st_mtime
    except OSError:
        return time.time()


__all__ = [
    "CACHE_ENV",
    "ENTRIES",
    "OFF",
    "SUFFIX",
    "UNUSED_DAYS",
    "cached",
    "directory",
    "key",
    "whole",
]

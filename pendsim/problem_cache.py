"""The on-disk cache of compiled collocation problems.

A problem on a rig's family (its parameters an input, :class:`pendsim.collocation.Family`)
serves every parameter set, so it is compiled once on a machine and kept: a later process
loads it (casadi's serialisation, its machine code linked from the cache) in a few tenths of
a second instead of compiling it again (seconds). This is what lets a lone ``pendsim plan
--param`` — one process, one warm plan — solve compiled.

Where: the directory ``$PENDSIM_CACHE`` (where set and not empty), else
``$XDG_CACHE_HOME/pendsim``, else ``~/.cache/pendsim``; ``PENDSIM_CACHE=off`` keeps no
cache. An entry is named by a hash of
everything its function depends on (casadi's version, the compiler and its flags, the
source of :mod:`pendsim.collocation`, the twin's expressions and the problem's shape), so a
changed twin, problem or compiler never loads a stale one. An entry is written whole or not
at all (to a temporary name, then renamed); one that cannot be loaded (its machine code
removed, a truncated file) is built again and replaced. A cache that cannot be written
(read-only, full) costs only the time: the problem is built in memory. Each build removes
what no entry uses any more: its own name's older machine code, and every entry not loaded
for :data:`UNUSED_DAYS` days (those a changed pendsim or casadi left behind).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

CACHE_ENV = "PENDSIM_CACHE"
OFF = "off"
UNUSED_DAYS = 30  # an entry not loaded for this long is removed by the next build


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


def cached(name: str, build: Callable[[dict], Any], options: dict) -> tuple[Any, bool]:
    """The casadi function of entry ``name`` and whether it came from the cache: loaded where
    it is there, else ``build(options)`` with ``options`` (casadi's compile options, as
    :func:`pendsim.collocation.compiled_options` gives them) pointed at a directory of the
    entry's own in the cache, and saved."""
    import casadi as ca

    root = directory()
    if root is None or not options:
        return build(options), False
    entry = root / f"{name}.casadi"
    if entry.is_file():
        try:
            function = ca.Function.load(str(entry))
        except RuntimeError:  # its machine code gone, or the file cut short: built again
            pass
        else:
            with contextlib.suppress(OSError):
                os.utime(entry)  # its last use, for pruning
            return function, True
    try:
        root.mkdir(parents=True, exist_ok=True)
        objects = tempfile.mkdtemp(prefix=f"{name}-", dir=root)  # this build's machine code
    except OSError:
        return build(options), False
    jit = options["jit_options"] | {"directory": objects + os.sep}
    function = build(options | {"jit_serialize": "link", "jit_options": jit})
    partial = root / f".{name}.{os.getpid()}.partial"
    try:
        function.save(str(partial))
        os.replace(partial, entry)
    except (OSError, RuntimeError):
        partial.unlink(missing_ok=True)
    else:
        _prune(root, name, Path(objects))
    return function, False


def _prune(root: Path, name: str, objects: Path) -> None:
    # entry ``name``'s older machine code (an hour old: not another process's build of the
    # same entry under way), and every entry unused for UNUSED_DAYS with its machine code
    now = time.time()
    unused = now - UNUSED_DAYS * 86400.0
    stale = {p.stem for p in root.glob("*.casadi") if p.stem != name and _mtime(p) < unused}
    for path in root.iterdir():
        owner = path.name.split("-")[0]
        if path.is_dir() and path != objects:
            if owner in stale or (owner == name and _mtime(path) < now - 3600.0):
                shutil.rmtree(path, ignore_errors=True)
        elif path.suffix == ".casadi" and path.stem in stale:
            path.unlink(missing_ok=True)


def _mtime(path: Path) -> float:
    try:
        return path.stat().st_mtime
    except OSError:
        return time.time()


__all__ = ["CACHE_ENV", "OFF", "UNUSED_DAYS", "cached", "directory", "key"]

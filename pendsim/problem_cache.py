"""The on-disk cache of compiled collocation problems.

A problem on a rig's family (its parameters an input, :class:`pendsim.collocation.Family`)
serves every parameter set, so it is compiled once on a machine and kept: a later process
loads it (casadi's serialisation, its machine code linked from the cache) in a few tenths of
a second instead of compiling it again (seconds). This is what lets a lone ``pendsim plan
--param`` — one process, one warm plan — solve compiled.

Where: the directory ``$PENDSIM_CACHE``, else ``$XDG_CACHE_HOME/pendsim``, else
``~/.cache/pendsim``; ``PENDSIM_CACHE=off`` keeps no cache. An entry is named by a hash of
everything its function depends on (casadi's version, the compiler and its flags, the
source of :mod:`pendsim.collocation`, the twin's expressions and the problem's shape), so a
changed twin, problem or compiler never loads a stale one. An entry is written whole or not
at all (to a temporary name, then renamed); one that cannot be loaded (its machine code
removed, a truncated file) is built again and replaced. A cache that cannot be written
(read-only, full) costs only the time: the problem is built in memory.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

CACHE_ENV = "PENDSIM_CACHE"
OFF = "off"


def directory() -> Path | None:
    """The cache's directory (not necessarily there yet), or None where it is off."""
    value = os.environ.get(CACHE_ENV)
    if value is not None:
        return None if value.strip().lower() == OFF else Path(value).expanduser()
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
            return ca.Function.load(str(entry)), True
        except RuntimeError:  # its machine code gone, or the file cut short: built again
            pass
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
    return function, False


__all__ = ["CACHE_ENV", "OFF", "cached", "directory", "key"]

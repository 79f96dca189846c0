"""Files written whole or not at all. A leaf module: the standard library and pendsim's
``InputError`` only.

Every file pendsim writes goes to a temporary name in its directory first and is renamed onto
its target when complete, so an interrupted or failing writer leaves the old file (if any)
and no partial one.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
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

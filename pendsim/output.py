"""Writing results to disk: every file goes to a temporary name in its directory first and is
renamed when complete, so an interrupted run never leaves a half-written file."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from pendsim.simulate import Trajectory


def prepare_directory(directory: str | os.PathLike) -> Path:
    """Create ``directory`` if needed and check it can be written; ``ValueError`` otherwise."""
    path = Path(directory)
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".pendsim-probe-"):
            pass
    except OSError as error:
        raise ValueError(f"--out {str(path)!r} cannot be written: {error.strerror}") from None
    return path


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; rename it onto ``target`` on success."""
    target = Path(target)
    handle, name = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.name}.", suffix=target.suffix
    )
    os.close(handle)
    temporary = Path(name)
    try:
        yield temporary
        os.replace(temporary, target)
    finally:
        temporary.unlink(missing_ok=True)


def write_csv(trajectory: Trajectory, target: str | os.PathLike) -> Path:
    """``trajectory`` as CSV: one header row naming the columns, full float precision."""
    with atomic_path(target) as temporary:
        np.savetxt(
            temporary,
            trajectory.data,
            delimiter=",",
            header=",".join(trajectory.columns),
            comments="",
            fmt="%.17g",
        )
    return Path(target)

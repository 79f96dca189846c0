"""Where the rigs' MJCF files are, in a checkout, an editable install or an installed wheel.

The files live in ``models/`` at the top of the repository; the wheel carries them as
``pendsim/models/``. Nothing here reads or parses them.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent
# First the wheel's copy, then the checkout's (also what an editable install sees).
_SEARCH = (_PACKAGE_DIR / "models", _PACKAGE_DIR.parent / "models")


def models_dir() -> Path:
    """The directory holding the shipped ``*.xml`` models.

    Raises:
        FileNotFoundError: if neither the installed nor the checkout location exists.
    """
    for candidate in _SEARCH:
        if candidate.is_dir() and any(candidate.glob("*.xml")):
            return candidate
    searched = ", ".join(str(p) for p in _SEARCH)
    raise FileNotFoundError(f"pendsim's MJCF models were not found; looked in: {searched}")


def model_path(filename: str) -> Path:
    """Path of one shipped model file, e.g. ``model_path("cartpole.xml")``."""
    path = models_dir() / filename
    if not path.is_file():
        available = ", ".join(sorted(p.name for p in models_dir().glob("*.xml")))
        raise FileNotFoundError(f"model file {filename!r} not found; available: {available}")
    return path

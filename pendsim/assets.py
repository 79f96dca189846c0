"""Where the rigs' MJCF files are, in a checkout, an editable install or an installed wheel,
and a rig's MJCF text compiled with the shared files it includes.

The files live in ``models/`` at the top of the repository; the wheel carries them as
``pendsim/models/``. MuJoCo is imported only to compile.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import mujoco

# The files every rig includes, relative to models/.
COMMON_FILES = ("common/visual.xml", "common/assets.xml", "common/scene.xml")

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


@lru_cache(maxsize=1)
def common_includes() -> dict[str, bytes]:
    """The shared files' contents, by the name the rigs include them under."""
    root = models_dir()
    return {name: (root / name).read_bytes() for name in COMMON_FILES}


def spec_from_text(xml: str) -> mujoco.MjSpec:
    """An ``MjSpec`` from a rig's MJCF text, its shared includes resolved."""
    import mujoco

    return mujoco.MjSpec.from_string(xml, include=common_includes())

"""Take one still frame from each demo video, for the README (small PNGs).

pendsim demo --out out && python scripts/demo_stills.py out docs
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from PIL import Image

from pendsim.files import atomic_path
from pendsim.render import read_video

# (rig, scenario, time of the still in s, file name)
STILLS = (
    ("cartpole", "swingup", 1.9, "cartpole_swingup.png"),
    ("unam_double_pendulum", "swingup", 1.1, "unam_double_pendulum_swingup.png"),
    ("double_cartpole", "swingup", 0.8, "double_cartpole_swingup.png"),
    ("dfki_pendubot", "swingup", 2.0, "dfki_pendubot_swingup.png"),
)
WIDTH = 320  # px: the stills are shown small


def still(video: Path, at: float) -> np.ndarray:
    """The frame nearest ``at`` seconds into ``video``."""
    meta, frames = read_video(video)
    if not len(frames):
        raise ValueError(f"{video} has no frames")
    return frames[min(round(at * meta["fps"]), len(frames) - 1)]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("demo_dir", nargs="?", default="out")
    parser.add_argument("target_dir", nargs="?", default="docs")
    args = parser.parse_args(argv)
    target = Path(args.target_dir)
    target.mkdir(parents=True, exist_ok=True)
    for rig, scenario, at, name in STILLS:
        frame = Image.fromarray(still(Path(args.demo_dir) / rig / scenario / "video.mp4", at))
        size = (WIDTH, round(WIDTH * frame.height / frame.width))
        frame = frame.resize(size, Image.Resampling.LANCZOS)
        with atomic_path(target / name) as temporary:
            frame.save(temporary, format="png", optimize=True)
        print(target / name)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Write the UNAM rig's sample recording (synthetic, and said so in its header).

The rig is the documented one with its friction and motor changed (TRUTH below), driven from
rest hanging by random voltage steps; its encoders round to whole counts after half a count
of Gaussian noise. ``pendsim identify unam_double_pendulum --measured <the file> --fit
b1,b2,fc1,fc2,ka`` should find TRUTH within its intervals. ``--check`` writes nothing and
exits 1 if the shipped file differs from what would be written.

python scripts/make_sample_recording.py
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from pendsim import recordings, rigs

RIG = rigs.get("unam_double_pendulum")
TRUTH = {"b1": 0.0026, "b2": 0.00028, "fc1": 0.002, "fc2": 0.0002, "ka": 0.0709}
DURATION, AMPLITUDE, NOISE, SEED = 3.0, 8.0, 0.5, 1  # s, V, counts σ, seed
TARGET = RIG.folder / "recordings" / "sample.csv"


def text() -> str:
    truth = RIG.Params(**TRUTH)
    u = recordings.random_steps(DURATION, RIG.control_period, amplitude=AMPLITUDE, seed=SEED)
    recording = recordings.synthetic_recording(RIG, truth, u, noise=NOISE, seed=SEED)
    comment = (
        f"pendsim sample recording of {RIG.name}: SYNTHETIC, simulated by pendsim, not "
        "measured.\n"
        f"The documented rig with {', '.join(f'{k}={v:g}' for k, v in TRUTH.items())};\n"
        f"from rest hanging, random steps within ±{AMPLITUDE:g} V held 0.1-0.3 s; encoders\n"
        f"rounded to whole counts (1200/rev) after {NOISE:g} count of Gaussian noise.\n"
        "Written by scripts/make_sample_recording.py. Format: docs/identification.md."
    )
    return recordings.recording_text(recording, comment=comment)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare only; exit 1 on a change")
    args = parser.parse_args(argv)
    new = text()
    current = TARGET.read_text(encoding="utf-8") if TARGET.is_file() else None
    if args.check:
        print(f"{TARGET}: {'up to date' if current == new else 'differs'}")
        return 0 if current == new else 1
    from pendsim.files import write_text

    write_text(TARGET, new)
    print(f"{TARGET}: written")
    return 0


if __name__ == "__main__":
    sys.exit(main())

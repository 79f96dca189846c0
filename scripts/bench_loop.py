"""The bench-to-model loop on the cart-pole, with simavr standing in for the board.

A "bench rig" (the MuJoCo cart-pole with TRUTH in place of two documented values, as a real
rig differs from its data sheet) runs the firmware:

1. ``pendsim firmware cartpole --mode excite --simulate``: the excitation firmware records a
   forced response (its serial log, read as ``pendsim record`` reads it, in recording.csv);
2. ``pendsim identify cartpole --fit B,l,delay``: the fit of its friction, pendulum length and
   input latency (params.json);
3. ``pendsim gains`` and ``pendsim export --form fixed --target atmega2560`` redo the design
   with the fitted parameters;
4. ``pendsim firmware cartpole --design lqr --params-file …``: the firmware rebuilt with the
   new law, and run on the bench rig (``--simulate --scenario disturbance``), beside the
   firmware with the documented law.

It prints each step's figures and writes everything under --out (default out/bench_loop).

python scripts/bench_loop.py [--out DIR] [--duration S]
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pendsim import cli, identify, rigs
from pendsim.recordings import read_recording

RIG = rigs.get("cartpole")
TRUTH = {"B": 4.5e-4, "l": 0.38}  # the bench rig: 50 % more friction, a 2 cm shorter pendulum
FIT = "B,l,delay"
DESIGN, SCENARIO = "lqr", "disturbance"


def _run(argv: list[str]) -> None:
    print("$ pendsim " + " ".join(argv))
    status = cli.main(argv)
    if status != 0:
        raise SystemExit(status)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/bench_loop", help="output directory")
    parser.add_argument(
        "--duration", type=float, default=4.0, help="seconds of each balance run (4)"
    )
    args = parser.parse_args(argv)
    out = Path(args.out)
    bench = [f"--plant-param={name}={value}" for name, value in TRUTH.items()]
    quiet = ["--no-video", "--no-plot"]
    # 1. the forced response, recorded through the firmware's serial log
    _run(["firmware", "cartpole", "--mode", "excite", "--simulate", *bench, *quiet,
          "--out", str(out / "excite")])  # fmt: skip
    recording = out / "excite" / "recording.csv"
    # 2. identify, with and without the input's latency
    _run(["identify", "cartpole", "--measured", str(recording), "--fit", FIT,
          "--out", str(out / "identify")])  # fmt: skip
    fitted = out / "identify" / "params.json"
    without = identify.fit(RIG, read_recording(RIG, recording), FIT.split(",")[:-1])
    # 3. the design and its export with the fitted parameters
    _run(["gains", "cartpole", "--params-file", str(fitted)])
    _run(["export", "cartpole", "--design", DESIGN, "--form", "fixed", "--target", "atmega2560",
          "--params-file", str(fitted), "--out", str(out / "export")])  # fmt: skip
    # 4. the firmware rebuilt with it, and both laws on the bench rig
    finals = {}
    for name, extra in (("documented", []), ("fitted", ["--params-file", str(fitted)])):
        folder = out / f"firmware-{name}"
        _run(["firmware", "cartpole", "--design", DESIGN, *extra, "--simulate",
              "--scenario", SCENARIO, "--duration", str(args.duration), *bench, *quiet,
              "--out", str(folder)])  # fmt: skip
        trajectory = np.genfromtxt(folder / "trajectory.csv", delimiter=",", names=True)
        late = trajectory["time"] >= args.duration - 1.0
        finals[name] = {
            "bench": json.loads((folder / "bench.json").read_text(encoding="utf-8")),
            "slider_mm": 1e3 * float(np.max(np.abs(trajectory["slider"][late]))),
            "hinge_mrad": 1e3 * float(np.max(np.abs(trajectory["hinge"][late]))),
        }
    estimate = json.loads(fitted.read_text(encoding="utf-8"))
    print("\nthe loop, on a bench rig with " + ", ".join(f"{k} = {v:g}" for k, v in TRUTH.items()))
    for name in TRUTH:
        value = estimate["params"][name]
        print(f"  {name}: documented {getattr(RIG.Params(), name):g}, fitted {value:.6g}, "
              f"without the delay {without.estimate[name]:.6g}, bench {TRUTH[name]:g}")  # fmt: skip
    for name, final in finals.items():
        figures = final["bench"]
        print(
            f"  {DESIGN} from the {name} parameters on the bench rig: last second within "
            f"{final['slider_mm']:.2f} mm and {final['hinge_mrad']:.2f} mrad; worst latency "
            f"{figures['worst_latency']} cycles, worst loop {figures['worst_loop']}; "
            f"stop: {figures['stop'] or 'none'}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""``pendsim identify``: a rig's parameters fitted to a recording of its encoders and input."""

from __future__ import annotations

import argparse

from pendsim.cli.common import add_params, add_rig, params_from, rig_from

NAME = "identify"
HELP = "fit a rig's parameters to a recording of its encoders and input"
DESCRIPTION = (
    "Least squares of the named parameters: the MJCF simulated with the recorded input from "
    "rest at the first readings, its encoder readings against the recorded ones in counts. "
    "Prints each estimate with its 95 % interval, which the recording cannot tell apart, and "
    "the residual RMS in counts; writes DIR/identify.png (recorded, nominal, fitted) and "
    "DIR/params.json for --params-file. --fit may name delay: how long after its readings "
    "each input took effect (within a sample; reported, not written to params.json). "
    "Recording format: docs/identification.md."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_rig(parser)
    parser.add_argument(
        "--measured", metavar="FILE.csv", required=True, help="time, each encoder, u (CSV)"
    )
    parser.add_argument(
        "--fit",
        metavar="NAME[,NAME…]",
        required=True,
        help="the parameters to estimate (and delay: the input's latency)",
    )
    add_params(parser, "hold a parameter at this value, fitted or not (repeatable)")
    parser.add_argument(
        "--out", metavar="DIR", default=None, help="output directory (out/RIG/identify)"
    )


def run(args: argparse.Namespace) -> None:
    from pathlib import Path

    import numpy as np

    from pendsim import identify, plots
    from pendsim.files import output_directory
    from pendsim.recordings import read_recording, simulate_readings

    rig = rig_from(args)
    params = params_from(rig, args)
    names = identify.check_names(rig, args.fit.split(","), params)
    recording = read_recording(rig, args.measured, name="--measured")
    out = args.out or f"out/{rig.name}/identify"
    with output_directory(out, name="--out") as directory:  # every bad input has failed by now
        found = identify.fit(rig, recording, names, params=params)
        first = recording.matrix()[0]
        start = np.array([found.start[s] for s in rig.sensors])
        nominal, fitted = simulate_readings(
            rig,
            [params, found.params],
            recording,
            offsets=np.array([0 * first, start - first]),
            delays=np.array([0.0, found.estimate.get(identify.DELAY, 0.0)]),
        )
        units = {j.sensor: "m" if j.kind == "slide" else "rad" for j in rig.joints}
        plot = plots.plot_identification(
            recording.time,
            recording.readings,
            dict(zip(rig.sensors, nominal.T, strict=True)),
            dict(zip(rig.sensors, fitted.T, strict=True)),
            recording.u,
            directory / "identify.png",
            units=units,
            input_unit=rig.input_unit,
            title=f"{rig.name}: {Path(args.measured).name}, nominal and fitted model",
        )
        note = {"fit": {"recording": str(args.measured), **found.summary()}}
        written = found.params.write(directory / "params.json", rig=rig.name, note=note)
    duration = recording.time[-1] + recording.dt
    print(
        f"{rig.name}: {', '.join(names)} fitted to {args.measured} "
        f"({found.samples} samples, {duration:g} s; {found.evaluations} simulations)"
    )
    print(f"  {'parameter':<11}{'nominal':>12}{'estimate':>12}   {'95 % interval':<26}unit")
    for n in names:
        low, high = found.interval[n]
        interval = "—" if n in found.no_effect else f"[{low:.5g}, {high:.5g}]"
        print(
            f"  {n:<11}{found.nominal[n]:>12.4g}{found.estimate[n]:>12.4g}   {interval:<26}"
            f"{'s' if n == identify.DELAY else rig.Params.unit(n)}"
        )
    rms = "; ".join(
        f"{s} {found.residual_rms_nominal[s]:.3g} nominal → "
        f"{found.residual_rms_fitted[s]:.3g} fitted"
        for s in rig.sensors
    )
    floor = ", ".join(f"{s} {found.reading_floor[s]:.3g}" for s in rig.sensors)
    print(f"  residual RMS in counts: {rms}; the readings' own error: {floor}")
    for s in found.misses:
        print(
            f"  the model misses something: {s}'s fitted residual is "
            f"{found.residual_rms_fitted[s]:.3g} counts RMS, above {identify.MISSES:g}× the "
            f"readings' own {found.reading_floor[s]:.3g}. Likely causes: a parameter left at "
            "its documented value (fit it), the readings taken a fraction of a sample before "
            "the input is applied (fit delay), a recording whose period is not the rig's, or "
            "something the model lacks"
        )
    for a, b, r in found.confounded:
        print(
            f"  not identifiable from this recording: {a} and {b} (correlation {r:+.3f}); "
            f"hold one with --param and fit the other, or record a richer input"
        )
    for n in found.no_effect:
        print(
            f"  not identifiable: {n} does not move the readings of this recording "
            f"(held at {found.nominal[n]:g})"
        )
    print(f"  wrote {plot}")
    print(f"  wrote {written} (read it back with --params-file)")

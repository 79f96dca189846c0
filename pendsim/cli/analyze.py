"""``pendsim analyze``: modes and structure of every rig at every equilibrium."""

from __future__ import annotations

import argparse

from pendsim import rigs
from pendsim.cli.common import add_rig

NAME = "analyze"
HELP = "modes and structure of every rig at every equilibrium"
DESCRIPTION = (
    "For each rig and equilibrium: unstable modes, Kalman condition numbers, and MuJoCo's A "
    "against the analytic one."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_rig(parser, optional=True, help_text="only this rig (default: all)")


def run(args: argparse.Namespace) -> None:
    import numpy as np

    from controllers import analyze
    from pendsim.linearization import linearize_rig

    chosen = [rigs.get(args.rig)] if args.rig else list(rigs.RIGS.values())
    print(
        f"{'rig':<22}{'equilibrium':<12}{'unstable modes':>15}{'ctrb cond':>12}"
        f"{'obsv cond':>12}{'|ΔA|/|A| vs analytic':>24}"
    )
    for rig in chosen:
        for equilibrium in rig.equilibria:
            lin = linearize_rig(rig, at=equilibrium)
            result = analyze(lin.A, lin.B, lin.C, lin.D)
            a_ref, _ = rig.analytic_linearization(lin.x0, 0.0)
            error = np.max(np.abs(lin.A - a_ref)) / np.max(np.abs(a_ref))
            ctrb = f"{result.controllability_condition:.3g}" if result.controllable else "uncontr."
            obsv = f"{result.observability_condition:.3g}" if result.observable else "unobs."
            print(
                f"{rig.name:<22}{equilibrium:<12}{len(result.unstable_eigenvalues):>15d}"
                f"{ctrb:>12}{obsv:>12}{error:>24.2e}"
            )

"""``pendsim analyze``: modes and structure of every rig at every equilibrium."""

from __future__ import annotations

import argparse

from pendsim import systems
from pendsim.cli.common import add_system

NAME = "analyze"
HELP = "modes and structure of every rig at every equilibrium"
DESCRIPTION = (
    "For each rig and equilibrium: unstable modes, Kalman condition numbers, and MuJoCo's A "
    "against the analytic one."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_system(parser, optional=True, help_text="only this rig (default: all)")


def run(args: argparse.Namespace) -> None:
    import numpy as np

    from controllers import analyze
    from pendsim.linearization import linearize_system

    names = [args.system] if args.system else list(systems.SYSTEMS)
    print(
        f"{'system':<22}{'equilibrium':<12}{'unstable modes':>15}{'ctrb cond':>12}"
        f"{'obsv cond':>12}{'|ΔA|/|A| vs analytic':>24}"
    )
    for name in names:
        module = systems.get(name)
        for equilibrium in module.RIG.equilibria:
            lin = linearize_system(module, at=equilibrium)
            result = analyze(lin.A, lin.B, lin.C, lin.D)
            a_ref, _ = systems.analytic_linearization(module, lin.x0, 0.0)
            error = np.max(np.abs(lin.A - a_ref)) / np.max(np.abs(a_ref))
            ctrb = f"{result.controllability_condition:.3g}" if result.controllable else "uncontr."
            obsv = f"{result.observability_condition:.3g}" if result.observable else "unobs."
            print(
                f"{name:<22}{equilibrium:<12}{len(result.unstable_eigenvalues):>15d}"
                f"{ctrb:>12}{obsv:>12}{error:>24.2e}"
            )

"""A study's figures: success fractions with Wilson intervals, where a curve crosses a level,
the robustness score, and the design's linear estimate of its region of attraction."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

import pendsim.studies.realaigym as realaigym
from controllers.laws import closed_loop_matrix
from pendsim import rigs
from pendsim.simulate import STATUSES
from pendsim.studies.plan import FACTOR_UNITS, StudyPlan
from pendsim.studies.run import StudyResult, chunk_law

Z95 = 1.959963984540054  # the standard normal's 97.5 % point


def wilson_interval(successes: int, trials: int) -> tuple[float, float]:
    """The 95 % Wilson score interval of a success fraction (good at 0 and at 1 too)."""
    if trials == 0:
        return (math.nan, math.nan)
    p = successes / trials
    z2 = Z95**2
    centre = (p + z2 / (2 * trials)) / (1 + z2 / trials)
    half = Z95 * math.sqrt(p * (1 - p) / trials + z2 / (4 * trials**2)) / (1 + z2 / trials)
    return (max(0.0, centre - half), min(1.0, centre + half))


def linear_estimate(
    plan: StudyPlan, *, observer: bool = True
) -> Callable[[np.ndarray, np.ndarray], np.ndarray] | None:
    """The design's linear estimate of its region of attraction in the map's plane, as
    ``V(a, b) / c`` (inside where ≤ 1): the largest level set ``xᵀPx ≤ c`` of the linear loop
    (on the plant model the law was designed on, P from ``AᵀPA − P = −I``) inside which the
    input stays unsaturated.

    ``observer=True``: the law as it runs, its observer starting at the operating point
    (what the map simulates; a guaranteed under-estimate for the linear model).
    ``observer=False``: the textbook estimate of the state feedback alone, ``u = −K·x`` on
    the true state. None for a law with no linear model (a swing-up switch), or no state
    feedback (a PID) when ``observer=False``.
    """
    import scipy.linalg

    rig = rigs.get(plan.rig)
    linear = chunk_law(plan.rig, plan.design, plan.base).linear()
    plant = linear.design_model() if linear is not None else None
    if linear is None or plant is None:
        return None  # not linear (a swing-up), or no plant model to close the loop on (a PID)
    n, p = plant.A.shape[0], plant.C.shape[0]
    feedback = linear.state_feedback()
    if observer:
        ctrl = linear.linear_controller()
        loop = closed_loop_matrix(plant, ctrl)
        gain = np.hstack([ctrl.D[:, :p] @ plant.C, ctrl.C])[0]  # u − u_op on [x − x_op; z]
    elif feedback is not None:
        loop = feedback.loop(plant)
        gain = -feedback.K[0]
    else:
        return None
    if np.max(np.abs(np.linalg.eigvals(loop))) >= 1:
        return None
    p_matrix = scipy.linalg.solve_discrete_lyapunov(loop.T, np.eye(len(loop)))
    limit = float(linear.u_max) - float(plant.u_op[0])
    level = limit**2 / float(gain @ np.linalg.solve(p_matrix, gain))
    inverse = np.linalg.inv(rig.report_map.matrix)
    names = rig.report_map.state_names
    first, second = (names.index(s) for s in plan.axes if s in names)

    def value(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        report = np.zeros((*np.shape(a), len(names)))
        report[..., first], report[..., second] = a, b
        x = report @ inverse.T
        full = np.concatenate([x, np.zeros((*x.shape[:-1], len(loop) - n))], axis=-1)
        return np.einsum("...i,ij,...j->...", full, p_matrix, full) / level

    return value


def summarize(result: StudyResult) -> dict:
    """The study's figures as plain data (what ``summary.json`` holds)."""
    plan = result.plan
    success = result.success
    summary: dict[str, Any] = {
        "rig": plan.rig,
        "design": plan.design,
        "study": plan.study,
        "seed": plan.seed,
        "params_changed": dict(plan.base),  # from the documented rig (a fitted set, --param)
        "runs": len(plan.runs),
        "where": result.where,
        "recomputed_chunks": result.recomputed,
        "seconds": round(result.seconds, 3),
        "runs_per_second": round(len(plan.runs) / result.seconds, 2) if result.seconds else None,
        "criterion": {
            "duration": plan.duration,
            "settle_band": plan.settle_band,
            "hold": plan.hold,
            "fail_band": plan.fail_band,
            "text": (
                "no divergence or end stop"
                + ("" if plan.fail_band is None else f" or joint beyond {plan.fail_band:.3g} rad")
                + f"; every pendulum joint within {plan.settle_band:g} rad of the target "
                f"({plan.equilibrium}) "
                f"over the last "
                f"{plan.hold:g} s of {plan.duration:g} s"
            ),
        },
        "success_fraction": float(success.mean()),
        "statuses": {s: int(sum(o["status"] == s for o in result.outcomes)) for s in STATUSES},
    }
    labels = [dict(run.label) for run in plan.runs]
    if plan.judge == "final":
        summary["criterion"]["text"] = (
            f"the final state after {plan.duration:g} s within "
            + ", ".join(f"{t:g}" for t in plan.tolerance)
            + f" of the target ({plan.equilibrium}) on MuJoCo's state, angles wrapped; "
            "no divergence or end stop"
        )
    if plan.study == "realaigym":
        summary.update(realaigym_summary(plan, labels, success))
    elif plan.study == "global":
        uptimes = np.array([o["uptime"] for o in result.outcomes])
        summary["criterion"]["text"] = (
            f"the share of {plan.duration:g} s with the tip above {plan.height:.3g} m over the "
            f"first hinge, the law interrupted {plan.axes['resets']} times by a PID reset to a "
            "random position (a run that diverges counts as down from then on)"
        )
        summary["uptime"] = float(uptimes.mean())
        summary["uptime_range"] = [float(uptimes.min()), float(uptimes.max())]
        summary["uptime_standard_error"] = (
            float(uptimes.std(ddof=1) / np.sqrt(len(uptimes))) if len(uptimes) > 1 else None
        )
        summary["uptimes"] = uptimes.tolist()
        summary["height_threshold"] = plan.height
        summary["reset_pid"] = plan.axes["pid"]
    elif plan.study == "roa":
        names = list(plan.axes)
        side = (len(plan.axes[names[0]]), len(plan.axes[names[1]]))
        summary["map"] = {
            "axes": plan.axes,
            "success": success.reshape(side[1], side[0]).astype(int).tolist(),
        }
        estimate = linear_estimate(plan)
        if estimate is not None:
            a, b = np.meshgrid(plan.axes[names[0]], plan.axes[names[1]])
            inside = estimate(a, b) <= 1
            summary["map"]["linear_estimate_inside"] = inside.astype(int).tolist()
            summary["map"]["linear_estimate_caught"] = (
                float(success.reshape(inside.shape)[inside].mean()) if inside.any() else None
            )
    elif plan.study == "robustness":
        per_factor = {}
        for factor, values in plan.axes.items():
            fractions = []
            for value in values:
                mine = [
                    o["success"]
                    for o, label in zip(result.outcomes, labels, strict=True)
                    if label["factor"] == factor and label["value"] == float(value)
                ]
                fractions.append(float(np.mean(mine)))
            per_factor[factor] = {
                "values": values,
                "unit": FACTOR_UNITS.get(factor, "× documented value"),
                "success_fraction": fractions,
            }
        summary["factors"] = per_factor
        summary["score"] = float(
            np.mean([f for v in per_factor.values() for f in v["success_fraction"]])
        )
    elif plan.study == "perturbed":
        wins = int(success.sum())
        low, high = wilson_interval(wins, len(success))
        summary["ci95"] = [low, high]
        summary["perturbation"] = (
            f"every one of {', '.join(plan.axes['factors'])} scaled at once, uniform in "
            f"±{plan.axes['spread']:.0%}; quantised encoders with {plan.axes['noise_counts']:g}"
            f" count of noise (σ); the input {plan.axes['delay']} sample late"
        )
        summary["runs_by_factor"] = {
            name: {
                "scales": [label[name] for label in labels],
                "success": [bool(o["success"]) for o in result.outcomes],
            }
            for name in plan.axes["factors"]
        }
    else:
        curve = []
        for size in plan.axes["size"]:
            mine = [
                o["success"]
                for o, label in zip(result.outcomes, labels, strict=True)
                if label["size"] == size
            ]
            low, high = wilson_interval(int(sum(mine)), len(mine))
            curve.append(
                {
                    "size": size,
                    "success_fraction": float(np.mean(mine)),
                    "ci95": [low, high],
                    "trials": len(mine),
                }
            )
        summary["curve"] = curve
        summary["perturbation"] = (
            f"each of {', '.join(plan.axes['perturbed'])} uniform in ±size about the target, "
            "the rest at the target, the observer at the operating point"
        )
        summary["curve_states"] = list(plan.axes["perturbed"])
        summary["size_at_70_percent"] = crossing(curve, 0.7)
    return summary


def realaigym_summary(plan: StudyPlan, labels: Sequence[dict], success: np.ndarray) -> dict:
    """The RealAIGym criteria's levels and scores, the nominal run's performance score, the
    scaling used and the leaderboard's figures (marked as theirs)."""
    rig = rigs.get(plan.rig)
    nominal = rig.Params().replace(**dict(plan.base))
    found = realaigym.scores(labels, success.tolist())
    performance = realaigym.nominal_performance(
        rig, plan.design, nominal, plan.runs[0].start, plan.duration
    )
    return {
        "criteria": found["criteria"],
        "categories": {c: found["criteria"][c]["score"] for c in realaigym.CRITERIA},
        "score": found["score"],
        "performance": performance,
        "scaling": {
            "model": plan.axes["model"],
            "velocity_noise_on": plan.axes["velocity_noise_sensors"],
            "input_fraction_of_6_Nm": plan.axes["input_fraction"],
            "force_per_input": plan.axes["force_per_input"],
            "tolerance": plan.axes["tolerance"],
        },
        "leaderboard": {
            "source": realaigym.LEADERBOARD_SOURCE,
            "entries": realaigym.LEADERBOARD,
            "performance": realaigym.PERFORMANCE_LEADERBOARD,
        },
    }


def crossing(curve: Sequence[dict], level: float) -> float | None:
    """The perturbation size at which the success curve first falls through ``level``
    (linear between the sizes tried); None if it never does."""
    for before, after in itertools.pairwise(curve):
        f0, f1 = before["success_fraction"], after["success_fraction"]
        if f0 >= level > f1:
            return before["size"] + (f0 - level) / (f0 - f1) * (after["size"] - before["size"])
    return None


__all__ = [
    "Z95",
    "crossing",
    "linear_estimate",
    "realaigym_summary",
    "summarize",
    "wilson_interval",
]

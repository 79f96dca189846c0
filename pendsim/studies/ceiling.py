"""The ceiling of a perturbed study: on how many of its plants a swing-up exists at all.

For each run of the study, a plan is solved on that plant's own parameters (the twin of the
true plant, warm-started from the shipped plan: the same transition, horizon, interval and
limits), followed by the rig's tracking designed on the true plant and caught by the design's
balance design computed for it, under the run's own noise, delay and seed, and judged as the
study judges. A run whose plan cannot be solved counts as a plant with no swing-up. The
fraction beside the design's own success says whether a shortfall is the controller's (the
ceiling is high) or the physics' (it is not).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from pendsim import planning, rigs
from pendsim.declarations import PlannedSwingup
from pendsim.designs import runnable_law
from pendsim.errors import InputError
from pendsim.studies.plan import StudyPlan
from pendsim.studies.run import run_chunk
from pendsim.studies.statistics import wilson_interval
from pendsim.tracking import planned_switch


def ceiling(plan: StudyPlan, *, progress: bool = True) -> dict:
    """The ceiling of ``plan`` (a ``perturbed`` study of a swing-up that follows a plan):
    ``fraction`` of its runs that succeed along their own plant's plan, its Wilson 95 %
    ``ci95``, ``planned`` (how many plans were solved), ``plan_seconds`` (median solve) and
    ``outcomes`` per run.

    Raises:
        InputError: a study other than ``perturbed``, or a design that follows no plan.
    """
    from tqdm import tqdm

    if plan.study != "perturbed":
        raise InputError(f"the ceiling is of a perturbed study; got {plan.study!r}")
    rig = rigs.get(plan.rig)
    spec = rig.design(plan.design)
    if not isinstance(spec, PlannedSwingup):
        raise InputError(
            f"the ceiling needs a design that follows a plan; {plan.design!r} is {spec.kind}"
        )
    shipped = planning.read_plan(rig, spec.plan)
    nominal = rig.Params().replace(**dict(plan.base))
    template = plan.chunks(1)[0]
    outcomes, seconds = [], []
    for run in tqdm(plan.runs, unit="plant", desc="ceiling", disable=None if progress else True):
        params = nominal.replace(**dict(run.params))
        began = time.perf_counter()
        try:
            route = planning.plan(rig, spec.start, spec.goal, params=params, warm=shipped)
        except InputError:
            outcomes.append({"planned": False, "success": False})
            continue
        seconds.append(time.perf_counter() - began)
        law = planned_switch(
            rig, spec, route, runnable_law(rig, spec.balance, params), params=params
        )
        chunk = dataclasses.replace(template, runs=(run,))
        outcome = run_chunk(chunk, law=law, threads=1)[0]
        outcomes.append({"planned": True, **outcome})
    wins = sum(o["success"] for o in outcomes)
    low, high = wilson_interval(wins, len(outcomes))
    return {
        "fraction": wins / len(outcomes),
        "ci95": [low, high],
        "planned": sum(o["planned"] for o in outcomes),
        "runs": len(outcomes),
        "plan_seconds": float(np.median(seconds)) if seconds else None,
        "outcomes": outcomes,
    }


__all__ = ["ceiling"]

"""The reports' experiments, run: a rig's declared scenarios (:class:`pendsim.declarations.
Scenario`) in closed loop on MuJoCo, with their one-screen figures.

``run_scenario(rig, name)`` designs on the nominal parameters (``design_params``) and
simulates on ``plant_params`` (default the same), so a parameter change between design and
plant is one argument. Starts are written in the report's coordinates and mapped to MuJoCo's.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from controllers.angles import wrap_angle
from controllers.laws import Law, LinearPlant, simulate_linear
from controllers.openloop import OpenLoop
from pendsim import rigs
from pendsim.declarations import Scenario
from pendsim.designs import runnable_law
from pendsim.errors import InputError
from pendsim.params import RigParams
from pendsim.rig import Rig
from pendsim.simulate import Trajectory, saturated_samples, simulate


def all_scenarios() -> dict[str, dict[str, Scenario]]:
    """Every rig's scenarios, by rig and name."""
    return {name: {s.name: s for s in rig.scenarios} for name, rig in rigs.RIGS.items()}


@dataclass(frozen=True, kw_only=True)
class Result:
    """A scenario's trajectory and its one-screen figures."""

    rig: Rig
    scenario: Scenario
    trajectory: Trajectory
    settling_time: float | None  # s; None if it never settles (or open loop)
    peak_input: float  # the largest |u| applied
    final_error: float  # the largest position deviation from target at the end (m or rad)
    saturated_samples: int  # samples at which the law asked for its whole authority
    plant_params: RigParams | None = None  # what the rig was simulated with (None: documented)


def scenario_law(rig: Rig, scenario: Scenario, params: RigParams | None = None) -> Law:
    """The law a scenario runs: its design's (its estimator alone with ``feedback=False``),
    or its open-loop schedule."""
    if scenario.open_loop is not None:
        schedule = scenario.open_loop
        return OpenLoop(
            dt=rig.control_period,
            signals=rig.signals,
            level=schedule.level,
            start=schedule.start,
            stop=schedule.stop,
        )
    if scenario.design is None:  # the declaration holds exactly one of the two
        raise InputError(f"scenario {scenario.name!r} has neither a design nor a schedule")
    law = runnable_law(rig, scenario.design, params)
    if scenario.feedback:
        return law
    linear = law.linear()
    estimator = linear.estimator() if linear is not None else None
    if estimator is None:
        raise InputError(f"design {scenario.design!r} has no observer to run alone")
    return estimator


def run_scenario(
    rig: str | Rig,
    name: str,
    *,
    duration: float | None = None,
    seed: int = 0,
    design_params: RigParams | None = None,
    plant_params: RigParams | None = None,
    law: Law | None = None,
) -> Result:
    """Design on ``design_params``, simulate on ``plant_params`` (defaults: documented);
    ``law`` in place of the scenario's own (a processor in the loop, say)."""
    rig = rigs.get(rig)
    scenario = rig.scenario(name)
    duration = scenario.duration if duration is None else duration
    if not np.isfinite(duration) or duration <= 0:
        raise InputError(f"duration must be a positive number of seconds; got {duration}")
    law = scenario_law(rig, scenario, design_params) if law is None else law
    x0 = rig.from_report(scenario.start)
    disturb: Callable[[float], float] | None = None
    if scenario.input_step is not None:
        at, value = scenario.input_step
        disturb = lambda t: value if t >= at else 0.0  # noqa: E731
    model = rig.build_model(plant_params)
    trajectory = simulate(
        model,
        law,
        x0,
        duration=duration,
        sensing=scenario.sensing,
        disturbances=scenario.disturbances,
        reference=scenario.reference,
        input_disturbance=disturb,
        seed=seed,
    )
    if scenario.linear_twin:
        linear = law.linear()
        plant = linear.design_model() if linear is not None else None
        if plant is None:
            raise InputError(f"design {scenario.design!r} has no linear model to run")
        trajectory = _with_linear_twin(trajectory, law, plant, x0)
    target = rig.equilibrium_state(scenario.equilibrium)
    limit = float(np.max(np.abs(model.actuator(rig.actuator).ctrlrange)))
    return Result(
        rig=rig,
        scenario=scenario,
        trajectory=trajectory,
        **_performance(scenario, rig, trajectory, target),
        saturated_samples=int(saturated_samples(trajectory, limit).size),
        plant_params=plant_params,
    )


def _with_linear_twin(
    trajectory: Trajectory, law: Law, plant: LinearPlant, x0: np.ndarray
) -> Trajectory:
    # The same law on its own linear sampled model, fed unquantised outputs.
    states = simulate_linear(law, plant, x0, len(trajectory.data))
    names = tuple(f"{s}_linear" for s in trajectory.state_names)
    return replace(
        trajectory, columns=trajectory.columns + names, data=np.hstack([trajectory.data, states])
    )


def _performance(scenario: Scenario, rig: Rig, run: Trajectory, x_target: np.ndarray) -> dict:
    # settling time, peak input and final error, in the joints' own units
    target = dict(zip(run.state_names, x_target, strict=True))
    if scenario.reference and rig.cart is not None:
        target[rig.cart.name] = scenario.reference

    def deviation(joint: str) -> np.ndarray:
        delta = run[joint] - target[joint]
        return np.asarray(wrap_angle(delta) if rig.joint(joint).kind == "hinge" else delta)

    final_error = max(abs(float(deviation(j)[-1])) for j in rig.joint_names)
    settling = None
    if scenario.design is not None and scenario.settle_joints:
        outside = np.zeros(len(run["time"]), dtype=bool)
        for joint in scenario.settle_joints:
            outside |= np.abs(deviation(joint)) > scenario.band
        if not outside[-1]:
            last = np.flatnonzero(outside)
            settling = float(run["time"][last[-1] + 1]) if last.size else 0.0
    return {
        "settling_time": settling,
        "peak_input": float(np.max(np.abs(run["u"]))),
        "final_error": final_error,
    }


__all__ = ["Result", "all_scenarios", "run_scenario", "scenario_law"]

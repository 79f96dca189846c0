"""The reports' experiments as named scenarios: a design, a start, what disturbs it, how long.

Each rig package has a ``scenarios.py`` holding ``SCENARIOS``, a tuple of :class:`Scenario`.
``run_scenario(system, name)`` designs on the nominal parameters (``design_params``) and
simulates on ``plant_params`` (default the same), so a parameter change between design and
plant is one argument. Starts are written in the report's coordinates and mapped to MuJoCo's.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from controllers.angles import wrap_angle
from controllers.laws import Law, LinearPlant, simulate_linear
from controllers.openloop import OpenLoop
from pendsim import systems
from pendsim.designs import runnable_law
from pendsim.errors import InputError
from pendsim.simulate import Disturbance, Sensing, Trajectory, saturated_samples, simulate


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """One documented experiment.

    ``design`` names the law (None: open loop with ``open_loop``'s schedule). ``start`` is in
    the report's coordinates and order. The run settles once every joint of ``settle_joints``
    stays within ``band`` (m or rad) of its target (the ``equilibrium``, with the cart at
    ``reference`` when there is one). ``feedback=False`` runs the design's observer with its
    input held at the operating point; ``linear_twin`` also runs the law on its own linear
    model, recorded as ``<state>_linear`` columns.
    """

    system: str
    name: str
    summary: str
    start: tuple[float, ...]
    duration: float  # s
    design: str | None = None
    open_loop: OpenLoop | None = None
    disturbances: tuple[Disturbance, ...] = ()
    reference: float = 0.0
    input_step: tuple[float, float] | None = None  # (time s, value) added to the input
    sensing: Sensing = field(default_factory=Sensing)
    linear_twin: bool = False
    settle_joints: tuple[str, ...] = ()
    band: float = 0.01
    feedback: bool = True
    equilibrium: str | None = None  # the target (default: the rig's default equilibrium)

    def __post_init__(self) -> None:
        if (self.design is None) == (self.open_loop is None):
            raise InputError(f"scenario {self.name!r} needs exactly one of design or open_loop")


def scenarios_of(system: str) -> dict[str, Scenario]:
    """A rig's scenarios by name."""
    module = systems.get(system)
    found = importlib.import_module(f"{module.__name__}.scenarios").SCENARIOS
    return {s.name: s for s in found}


def all_scenarios() -> dict[str, dict[str, Scenario]]:
    """Every rig's scenarios, by rig and name."""
    return {name: scenarios_of(name) for name in systems.SYSTEMS}


def get(system: str, name: str) -> Scenario:
    """A scenario by rig and name; ``InputError`` listing the rig's scenarios otherwise."""
    known = scenarios_of(system)
    if name not in known:
        raise InputError(
            f"unknown scenario {name!r} for {system}; expected one of: {', '.join(known)}"
        )
    return known[name]


@dataclass(frozen=True, kw_only=True)
class Result:
    """A scenario's trajectory and its one-screen figures."""

    scenario: Scenario
    trajectory: Trajectory
    settling_time: float | None  # s; None if it never settles (or open loop)
    peak_input: float  # the largest |u| applied
    final_error: float  # the largest position deviation from target at the end (m or rad)
    saturated_samples: int  # samples at which the law asked for its whole authority
    plant_params: object | None = None  # what the rig was simulated with (None: documented)


def run_scenario(
    system: str,
    name: str,
    *,
    duration: float | None = None,
    seed: int = 0,
    design_params: object | None = None,
    plant_params: object | None = None,
) -> Result:
    """Design on ``design_params``, simulate on ``plant_params`` (defaults: documented)."""
    scenario = get(system, name)
    module = systems.get(scenario.system)
    duration = scenario.duration if duration is None else duration
    if not np.isfinite(duration) or duration <= 0:
        raise InputError(f"duration must be a positive number of seconds; got {duration}")
    law: Law
    if scenario.open_loop is not None:
        law = scenario.open_loop
    else:
        law = runnable_law(module.NAME, scenario.design, design_params)
        if not scenario.feedback:
            linear = law.linear()
            estimator = linear.estimator() if linear is not None else None
            if estimator is None:
                raise InputError(f"design {scenario.design!r} has no observer to run alone")
            law = estimator
    x0 = module.from_report(scenario.start)
    disturb: Callable[[float], float] | None = None
    if scenario.input_step is not None:
        at, value = scenario.input_step
        disturb = lambda t: value if t >= at else 0.0  # noqa: E731
    model = module.build_model(plant_params)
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
    target = systems.equilibrium_state(module, scenario.equilibrium, model=model)
    limit = float(np.max(np.abs(model.actuator(module.RIG.actuator).ctrlrange)))
    return Result(
        scenario=scenario,
        trajectory=trajectory,
        **_performance(scenario, module.RIG, trajectory, target),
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


def _performance(scenario: Scenario, rig, run: Trajectory, x_target: np.ndarray) -> dict:
    # settling time, peak input and final error, in the joints' own units
    target = dict(zip(run.state_names, x_target, strict=True))
    if scenario.reference and rig.cart is not None:
        target[rig.cart.name] = scenario.reference

    def deviation(joint: str) -> np.ndarray:
        delta = run[joint] - target[joint]
        return wrap_angle(delta) if rig.joint(joint).kind == "hinge" else delta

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

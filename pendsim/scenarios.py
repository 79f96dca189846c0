"""The reports' experiments as named scenarios: a design, a start, what disturbs it, how long.

``run_scenario(system, name)`` designs on the nominal parameters (``design_params``) and
simulates on ``plant_params`` (default the same), so a parameter change between design and
plant is one argument. Starts are written in the report's coordinates and mapped to MuJoCo's.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from controllers.laws import OpenLoop
from controllers.swingup import wrap_angle
from pendsim import systems
from pendsim.designs import designs_for
from pendsim.simulate import Disturbance, Sensing, Trajectory, simulate


@dataclass(frozen=True)
class Scenario:
    """One documented experiment. ``design`` None means open loop with ``open_loop`` input."""

    system: str
    name: str
    summary: str
    start: tuple[float, ...]  # report coordinates and order
    duration: float  # s
    design: str | None = None
    open_loop: OpenLoop | None = None
    disturbances: tuple[Disturbance, ...] = ()
    reference: float = 0.0
    input_step: tuple[float, float] | None = None  # (time s, value) added to the input
    sensing: Sensing = field(default_factory=Sensing)
    linear_twin: bool = False  # also run the same law on the linear sampled model
    angles: tuple[str, ...] = ()  # MuJoCo joints whose deviation defines settling
    band: float = 0.01  # settled once those joints stay this close to target (rad or m)
    feedback: bool = True  # False: the design's observer runs, its input is held at zero
    equilibrium: str | None = None  # the target of an open-loop run (default: the rig's)


_U = systems.unam_double_pendulum.CONTROL_PERIOD
_C = systems.cartpole.CONTROL_PERIOD
_D = systems.double_cartpole.CONTROL_PERIOD
_THETA_DOWN = (np.radians(30.0), 0.0, 0.0, 0.0)
_UP_MINUS_5 = (np.pi - np.radians(5.0), 0.0, np.pi, 0.0)

SCENARIOS: dict[str, dict[str, Scenario]] = {
    "cartpole": {
        s.name: s
        for s in (
            Scenario(
                "cartpole",
                "disturbance",
                "LQR on the observer from (0.05, 0, 0.05, 0); a 0.05 N·m kick at 4 s",
                (0.05, 0.0, 0.05, 0.0),
                8.0,
                design="lqr",
                disturbances=(Disturbance("hinge", 4.0, 0.05, 0.01),),
                angles=("hinge",),
            ),
            # The controller does not know the 7 V: the observer's model is then wrong by a
            # constant force, and with 5 V of authority left the cart reaches its end stop
            # (the report's linear, unlimited simulation cannot show this).
            Scenario(
                "cartpole",
                "step_input",
                "integral servo from (0.05, 0, 0.05, 0); an unknown 7 V added to the "
                "input from 1 s",
                (0.05, 0.0, 0.05, 0.0),
                8.0,
                design="servo",
                input_step=(1.0, 7.0),
                angles=("hinge",),
            ),
            Scenario(
                "cartpole",
                "servo_step",
                "integral servo, step to r = −0.15 m from (0.1, 0, −0.05, 0.1)",
                (0.1, 0.0, -0.05, 0.1),
                8.0,
                design="servo",
                reference=-0.15,
                angles=("hinge",),
            ),
            Scenario(
                "cartpole",
                "observer",
                "observer from (0, 0, 0, 1) with zero input: the pendulum falls",
                (0.0, 0.0, 0.0, 1.0),
                0.6,
                design="observer",
                feedback=False,
            ),
            Scenario(
                "cartpole",
                "kalman",
                "LQR on the Kalman filter from (0, 0, 0.09, 0.2), noisy encoders",
                (0.0, 0.0, 0.09, 0.2),
                8.0,
                design="kalman",
                sensing=Sensing(noise_std=(2e-5, 1.3e-3)),
                angles=("hinge",),
            ),
            Scenario(
                "cartpole",
                "swingup",
                "energy swing-up from hanging at rest, caught by the LQG servo",
                (0.0, 0.0, np.pi, 0.0),
                30.0,
                design="swingup",
                angles=("hinge",),
            ),
        )
    },
    "unam_double_pendulum": {
        s.name: s
        for s in (
            Scenario(
                "unam_double_pendulum",
                "linear_vs_nonlinear",
                "digital pole placement + observer from θ1 − π = −5°, MuJoCo against the "
                "linear sampled model, unquantised",
                _UP_MINUS_5,
                10.0,
                design="pole_placement_digital",
                sensing=Sensing(quantize=False),
                linear_twin=True,
                angles=("shoulder", "elbow"),
            ),
            Scenario(
                "unam_double_pendulum",
                "free_response",
                "released from rest at θ1 = 30°, θ2 = 0, 0 V",
                _THETA_DOWN,
                15.0,
                open_loop=OpenLoop(dt=_U),
                equilibrium="down_down",
            ),
            Scenario(
                "unam_double_pendulum",
                "balance",
                "digital pole placement + observer at 5 ms, 0.3° encoders, from θ1 − π = −5°",
                _UP_MINUS_5,
                10.0,
                design="pole_placement_digital",
                angles=("shoulder", "elbow"),
                band=0.02,
            ),
        )
    },
    "double_cartpole": {
        s.name: s
        for s in (
            Scenario(
                "double_cartpole",
                "balance",
                "LQR + observer from θ1 = θ2 = 0.05 rad",
                (0.0, 0.05, 0.05, 0.0, 0.0, 0.0),
                8.0,
                design="lqr",
                angles=("hinge_1", "hinge_2"),
            ),
            Scenario(
                "double_cartpole",
                "pulse",
                "open loop from upright: a 1 N force pulse for 2 s",
                (0.0,) * 6,
                2.0,
                open_loop=OpenLoop(dt=_D, level=1.0, start=0.0, stop=2.0),
                equilibrium="up",
            ),
        )
    },
}


def get(system: str, name: str) -> Scenario:
    """A scenario by rig and name; ``ValueError`` listing the rig's scenarios otherwise."""
    module = systems.get(system)
    known = SCENARIOS[module.NAME]
    if name not in known:
        raise ValueError(
            f"unknown scenario {name!r} for {module.NAME}; expected one of: {', '.join(known)}"
        )
    return known[name]


@dataclass(frozen=True)
class Result:
    """A scenario's trajectory and its one-screen figures."""

    scenario: Scenario
    trajectory: Trajectory
    settling_time: float | None  # s; None if it never settles (or open loop)
    peak_input: float
    final_error: float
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
        raise ValueError(f"duration must be a positive number of seconds; got {duration}")
    if scenario.design is None:
        law = scenario.open_loop
        x_op = systems.equilibrium_state(module, scenario.equilibrium)
    else:
        law = designs_for(module.NAME, design_params)[scenario.design].law
        if not scenario.feedback:
            law = replace(law, K=np.zeros_like(law.K))
        x_op = getattr(law, "x_op", None)
        if x_op is None:
            x_op = systems.equilibrium_state(module)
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
        trajectory = _with_linear_twin(trajectory, law, x0)
    figures = _figures(scenario, trajectory, np.asarray(x_op))
    return Result(scenario, trajectory, *figures, plant_params=plant_params)


def _with_linear_twin(trajectory: Trajectory, law, x0: np.ndarray) -> Trajectory:
    # The same law on its own linear sampled model, fed unquantised outputs.
    x, state, rows = x0 - law.x_op, law.initial_state(), []
    for _ in range(len(trajectory.data)):
        rows.append(x + law.x_op)
        state, u, _ = law.step(state, law.C @ x + law.y_op, 0.0)
        x = law.A @ x + law.B @ (u - law.u_op)
    names = tuple(f"{s}_linear" for s in trajectory.state_names)
    return replace(
        trajectory,
        columns=trajectory.columns + names,
        data=np.hstack([trajectory.data, np.array(rows)]),
    )


def _figures(scenario: Scenario, run: Trajectory, x_op: np.ndarray) -> tuple:
    peak = float(np.max(np.abs(run["u"])))
    target = dict(zip(run.state_names, x_op, strict=True))
    if scenario.reference and "slider" in target:
        target["slider"] = scenario.reference
    positions = run.state_names[: len(run.state_names) // 2]
    final_error = max(abs(_wrapped(run[j][-1] - target[j], j)) for j in positions)
    settling = None
    if scenario.design is not None and scenario.angles:
        outside = np.zeros(len(run["time"]), dtype=bool)
        for joint in scenario.angles:
            outside |= np.abs(_wrapped(run[joint] - target[joint], joint)) > scenario.band
        if not outside[-1]:
            last = np.flatnonzero(outside)
            settling = float(run["time"][last[-1] + 1]) if last.size else 0.0
    return settling, peak, float(final_error)


def _wrapped(delta, joint: str):
    return delta if joint == "slider" else wrap_angle(delta)

"""A rig's designs computed from what it declares: gains, laws and closed-loop poles on the MuJoCo
linearisation.

Each rig declares its designs as recipes (:mod:`pendsim.declarations`: a balance design's
linear model, gain and estimator; a PID; a planned or an energy swing-up handing over to a
balance design); :func:`designs_for` computes every one. Every gain is for
``u = −K·(x − x_op)`` with ``x`` MuJoCo's state ``[qpos; qvel]`` (the order ``state_names``
gives); weights declared on the report's state are carried over with the rig's report map
``T`` (``Q_mujoco = Tᵀ·Q_report·T``). A design that runs in closed loop carries its discrete
law.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

import controllers as ctl
from controllers.laws import Law, LinearPlant, Signals, closed_loop_matrix
from controllers.observer import ObserverFeedback
from controllers.pid import OutputPID
from controllers.swingup import EnergyPump
from controllers.switch import HysteresisSwitch
from pendsim import rigs
from pendsim.declarations import (
    LQI,
    LQR,
    Balance,
    DesignSpec,
    EnergySwingup,
    Kalman,
    LinearModel,
    Luenberger,
    Measured,
    MPCSwingup,
    PIDDesign,
    Placement,
    PlannedSwingup,
    SampledSwingup,
)
from pendsim.errors import InputError
from pendsim.linearization import Linearization, linearize_rig
from pendsim.params import RigParams
from pendsim.planning import Plan, read_plan
from pendsim.predictive import predictive_swingup, reading_age
from pendsim.rig import Rig
from pendsim.sampling import sampled_switch
from pendsim.tracking import TrackingAlong, armed_at, catch_region, planned_switch, tracking_along


@dataclass(frozen=True, kw_only=True, eq=False)
class Design:
    """One design: gains, where they live, and the closed-loop poles they give.

    ``dt`` None is continuous time; ``law`` is the runnable discrete law (None for a design
    that is only a continuous gain); ``gains`` holds scalar gains of designs that are not
    matrices (a PID, a swing-up).
    """

    name: str
    kind: str
    state_names: tuple[str, ...]
    dt: float | None
    discretization: str | None
    closed_loop_poles: np.ndarray
    K: np.ndarray | None = None
    L: np.ndarray | None = None
    L_filter: np.ndarray | None = None
    law: Law | None = None
    gains: Mapping[str, float] | None = None

    def to_json(self) -> dict:
        """The ``pendsim gains --json`` entry: arrays as lists, poles as ``[re, im]`` pairs."""
        out: dict = {
            "kind": self.kind,
            "state_names": list(self.state_names),
            "dt": self.dt,
            "discretization": self.discretization,
        }
        for key, value in (("K", self.K), ("L", self.L), ("L_filter", self.L_filter)):
            if value is not None:
                out[key] = np.asarray(value).tolist()
        if self.gains is not None:
            out["gains"] = dict(self.gains)
        out["closed_loop_poles"] = [[float(p.real), float(p.imag)] for p in self.closed_loop_poles]
        return out


def designs_for(rig: str | Rig, params: RigParams | None = None) -> dict[str, Design]:
    """Every declared design of ``rig``, computed on ``params`` (default documented), in the
    order declared.

    Designs are values: the last few parameter sets' designs are kept, so asking again
    costs nothing (a swing-up linearises MuJoCo at every sample of its plan).
    """
    return dict(_designs(rigs.get(rig), params))


def runnable_law(rig: Rig, name: str, params: RigParams | None = None) -> Law:
    """The discrete law of one design; ``InputError`` naming the runnable ones otherwise."""
    rig.runnable(name)  # an unknown or continuous-time design fails here, naming the others
    return _law_of(designs_for(rig, params)[name])


def _law_of(design: Design) -> Law:
    if design.law is None:  # the declaration said it runs; its recipe gave no law
        raise InputError(f"design {design.name!r} has no discrete law")
    return design.law


@lru_cache(maxsize=8)
def _designs(rig: Rig, params: RigParams | None) -> dict[str, Design]:
    params = rig.Params() if params is None else params
    models: dict[tuple[str, str | None], _Model] = {}
    built: dict[str, Design] = {}
    for spec in rig.designs:
        built[spec.name] = _design(rig, spec, params, models, built)
    return built


@dataclass(frozen=True)
class _Model:
    # a linear model a design is computed on: MuJoCo's linearisation and the (A, B, C) used
    lin: Linearization
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    dt: float | None


def _model(rig: Rig, model: LinearModel, params: RigParams, cache: dict) -> _Model:
    key = (model.at, model.discretization)
    if key not in cache:
        dt = rig.control_period
        if model.discretization == "zoh":
            lin = linearize_rig(rig, at=model.at, params=params, dt=dt)
            cache[key] = _Model(lin, lin.A, lin.B, lin.C, dt)
        else:
            lin = linearize_rig(rig, at=model.at, params=params)
            if model.discretization is None:
                cache[key] = _Model(lin, lin.A, lin.B, lin.C, None)
            else:  # the continuous model mapped bilinearly, the feed-through ignored
                a, b, c, _ = ctl.c2d(lin.A, lin.B, lin.C, lin.D, dt=dt, method="tustin")
                cache[key] = _Model(lin, a, b, c, dt)
    return cache[key]


def _design(
    rig: Rig, spec: DesignSpec, params: RigParams, models: dict, built: dict[str, Design]
) -> Design:
    match spec:
        case Balance():
            return _balance(rig, spec, params, _model(rig, spec.model, params, models))
        case PIDDesign():
            return _pid(rig, spec, params, _model(rig, spec.model, params, models))
        case MPCSwingup():  # before PlannedSwingup, which it extends
            return _mpc_swingup(rig, spec, params, built[spec.balance])
        case PlannedSwingup():
            return _planned_swingup(rig, spec, params, built[spec.balance])
        case EnergySwingup():
            return _energy_swingup(rig, spec, params, built[spec.balance])
        case SampledSwingup():  # the balance design's gains, the sampling law before them
            caught = built[spec.balance]
            switch, figures = sampled_switch(rig, spec, _law_of(caught), params=params)
            return replace(caught, name=spec.name, kind=spec.kind, law=switch, gains=figures)
    raise InputError(f"{rig.name}: design {spec.name!r} is of no kind pendsim computes")


def _gain(rig: Rig, gain: Placement | LQR | LQI, m: _Model) -> tuple[ctl.Gain, np.ndarray | None]:
    # the state feedback and, for integral action, the output it integrates (Ci)
    dt = m.dt
    match gain:
        case Placement():
            poles = gain.poles if dt is None else ctl.map_poles(gain.poles, dt=dt)
            return ctl.acker(m.a, m.b, poles, dt=dt), None
        case LQR():
            q = rig.report_weights(np.diag(gain.q))
            if dt is None:
                return ctl.lqr(m.a, m.b, q, [[gain.r]]), None
            return ctl.dlqr(m.a, m.b, q, [[gain.r]], dt=dt), None
        case LQI():
            if dt is None:
                raise InputError(f"{rig.name}: integral action is designed in discrete time")
            n = m.a.shape[0]
            q = np.zeros((n + 1, n + 1))
            q[:n, :n] = rig.report_weights(np.diag(gain.q))
            q[n, n] = gain.q_integral
            ci = np.array([[1.0 if s == gain.integrate else 0.0 for s in m.lin.state_names]])
            return ctl.dlqi(m.a, m.b, ci, q, [[gain.r]], dt=dt), ci


def _estimator(
    estimator: Luenberger | Kalman | Measured, m: _Model
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, str]:
    # (the gain the law runs, the predictor gain whose poles are the observer's, the filter
    # gain if any, the estimator form)
    dt = m.dt
    match estimator:
        case Measured():
            # the current estimate x̂ = x̂⁻ + C⁻¹·(y − C·x̂⁻) = C⁻¹·y: the readings themselves
            n = m.a.shape[0]
            if m.c.shape != (n, n) or np.linalg.matrix_rank(m.c) < n:
                raise InputError(
                    f"a measured state needs a sensor for every state ({n}); the model has "
                    f"{m.c.shape[0]} of rank {np.linalg.matrix_rank(m.c)}"
                )
            if dt is None:
                raise InputError("a measured-state law is designed in discrete time")
            direct = np.linalg.inv(m.c)
            return direct, m.a @ direct, direct, "current"
        case Luenberger():
            poles = estimator.poles if dt is None else ctl.map_poles(estimator.poles, dt=dt)
            gain = ctl.luenberger(m.a, m.c, poles)
            return gain, gain, None, "predictor"
        case Kalman():
            if dt is None:
                raise InputError("the steady-state Kalman filter is designed in discrete time")
            found = ctl.dkalman(
                m.a,
                m.b,
                m.c,
                [[estimator.process_noise]],
                _measurement_noise(estimator.measurement_noise, m.lin.output_names),
                dt=dt,
            )
            return found.L_filter, found.L_predictor, found.L_filter, "current"


def _measurement_noise(noise: float | tuple[float, ...], readings: tuple[str, ...]) -> np.ndarray:
    # a Kalman filter's measurement-noise covariance: noise·I, or one variance per reading
    if not isinstance(noise, tuple):
        return float(noise) * np.eye(len(readings))
    variances = np.asarray(noise, dtype=float)
    if variances.shape != (len(readings),) or not np.all(np.isfinite(variances) & (variances > 0)):
        raise InputError(
            f"measurement_noise must be one positive variance or one per reading "
            f"({', '.join(readings)}); got {noise}"
        )
    return np.diag(variances)


def _delay_samples(estimator: Luenberger | Kalman | Measured | None, dt: float | None) -> int:
    # the readings' declared age in whole periods (a Kalman filter's delay)
    delay = estimator.delay if isinstance(estimator, Kalman) else 0.0
    if dt is None:  # a continuous design: no samples to count (its Kalman is refused anyway)
        return 0
    samples = round(delay / dt)
    if delay < 0 or not math.isclose(samples * dt, delay, abs_tol=1e-9):
        raise InputError(f"a Kalman filter's delay must be whole periods of {dt} s; got {delay}")
    return samples


def _balance(rig: Rig, spec: Balance, params: RigParams, m: _Model) -> Design:
    names = m.lin.state_names
    gain = ci = None
    if spec.gain is not None:
        gain, ci = _gain(rig, spec.gain, m)
    estimate = _estimator(spec.estimator, m) if spec.estimator is not None else None
    law = None
    if spec.runs and gain is not None and estimate is not None:
        law = observer_feedback(
            m.lin,
            K=gain.K,
            L=estimate[0],
            u_max=float(params.u_max),
            model=(m.a, m.b, m.c),
            dt=m.dt,
            form=estimate[3],
            Ci=ci,
            delay=_delay_samples(spec.estimator, m.dt),
        )
    poles = []
    shows_gain = spec.shows in ("gain", "both") and gain is not None
    shows_estimator = spec.shows in ("estimator", "both") and estimate is not None
    if gain is not None and shows_gain:
        poles.append(gain.poles)
    if estimate is not None and shows_estimator:
        poles.append(observer_poles(m.a, estimate[1], m.c))
    state_names = (*names, "integral") if ci is not None and shows_gain else names
    return Design(
        name=spec.name,
        kind=spec.kind,
        state_names=state_names,
        dt=m.dt,
        discretization=spec.model.discretization,
        closed_loop_poles=np.concatenate(poles) if poles else np.zeros(0),
        K=gain.K if gain is not None and shows_gain else None,
        L=estimate[1] if estimate is not None and shows_estimator else None,
        L_filter=estimate[2] if estimate is not None and shows_estimator else None,
        law=law,
    )


def _pid(rig: Rig, spec: PIDDesign, params: RigParams, m: _Model) -> Design:
    if m.dt is None:
        raise InputError(f"{rig.name}: a PID is designed in discrete time")
    gains = dict(spec.gains)
    sensor = rig.joint(spec.output).sensor
    lin = m.lin
    _, y_op = operating_point(lin)
    law = OutputPID(
        pid=ctl.PID(dt=m.dt, u_max=float(params.u_max), **gains),
        output=sensor,
        signals=Signals(outputs=lin.output_names, inputs=lin.input_names),
        y_op=float(y_op[lin.output_names.index(sensor)]),
    )
    x_op, y_op = operating_point(lin)
    plant = LinearPlant(A=m.a, B=m.b, C=m.c, dt=m.dt, x_op=x_op, y_op=y_op, u_op=lin.u0)
    return Design(
        name=spec.name,
        kind=spec.kind,
        state_names=(spec.output,),
        dt=m.dt,
        discretization=spec.model.discretization,
        closed_loop_poles=np.linalg.eigvals(closed_loop_matrix(plant, law.linear_controller())),
        law=law,
        gains=gains,
    )


@lru_cache(maxsize=8)
def _along(rig: Rig, plan: str, params: RigParams) -> tuple[Plan, TrackingAlong]:
    # a shipped plan and its tracking arrays, shared by the designs that follow it
    route = read_plan(rig, plan)
    return route, tracking_along(rig, route, params=params)


def _following(
    rig: Rig, spec: PlannedSwingup, along: TrackingAlong, switch: HysteresisSwitch, gains: dict
) -> Design:
    # a design that follows a plan: its gains and poles are the tracking's at the goal
    return Design(
        name=spec.name,
        kind=spec.kind,
        state_names=along.signals.estimates,
        dt=rig.control_period,
        discretization="zoh",
        closed_loop_poles=np.linalg.eigvals(along.A[-1] - along.B[-1] @ along.gains[-1]),
        K=along.gains[0],
        law=switch,
        gains={
            **gains,
            "catch_angle": spec.catch,
            "catch_after": switch.catch_after,
            "release_angle": spec.release,
        },
    )


def _planned_swingup(rig: Rig, spec: PlannedSwingup, params: RigParams, balance: Design) -> Design:
    route, along = _along(rig, spec.plan, params)
    switch = planned_switch(rig, spec, route, _law_of(balance), params=params, along=along)
    figures = {
        "horizon": float(route.spec.horizon),
        "samples": len(route.time),
        "peak_planned_input": float(np.max(np.abs(route.inputs))),
    }
    return _following(rig, spec, along, switch, figures)


def _mpc_swingup(rig: Rig, spec: MPCSwingup, params: RigParams, balance: Design) -> Design:
    route, along = _along(rig, spec.plan, params)
    region = catch_region(rig, route.spec.goal, spec.catch, spec.release, states=True)
    armed = armed_at(rig, route, region, spec.catch)
    law = predictive_swingup(
        rig,
        route,
        horizon=spec.horizon,
        step=spec.step,
        params=params,
        iterations=spec.iterations,
        along=along,
        arrive_after=round(armed / rig.control_period),
        rejoins=spec.rejoins,
        delay=spec.delay,
        rail_margin=spec.rail_margin,
    )
    switch = HysteresisSwitch(
        first=law, second=_law_of(balance), region=region, catch_after=armed, arrived=law.arrived
    )
    figures = {
        "plan_horizon": float(route.spec.horizon),
        "mpc_step": law.every * law.dt,
        "mpc_horizon": law.horizon * law.every * law.dt,
        "latency": law.latency,
        "reading_age": spec.reading_age,
    }
    design = _following(rig, spec, along, switch, figures)
    if not spec.reading_age:  # else the readings' age found on line, around the switch
        return design
    return replace(design, law=reading_age(rig, switch, law, along, longest=spec.reading_age))


def _energy_swingup(rig: Rig, spec: EnergySwingup, params: RigParams, balance: Design) -> Design:
    cart = rig.cart
    hinges = rig.pendulum_joints
    if cart is None or len(hinges) != 1:
        raise InputError(f"{rig.name}: energy pumping swings one pendulum on a cart")
    lin = linearize_rig(rig, at=spec.goal, params=params)
    pump = EnergyPump(
        plant=spec.plant(params),
        dt=rig.control_period,
        u_max=float(params.u_max),
        signals=lin.signals,
        x_output=cart.sensor,
        theta_output=hinges[0].sensor,
    )
    switch = HysteresisSwitch(
        first=pump,
        second=_law_of(balance),
        region=catch_region(rig, spec.goal, spec.catch, spec.release, states=False),
    )
    return Design(
        name=spec.name,
        kind=spec.kind,
        # it hands over to the balance design: its gains are the balance design's
        state_names=balance.state_names,
        dt=balance.dt,
        discretization=balance.discretization,
        closed_loop_poles=balance.closed_loop_poles,
        K=balance.K,
        L=balance.L,
        L_filter=balance.L_filter,
        law=switch,
        gains={
            "a_max": pump.a_max,
            "travel": pump.travel,
            "catch_angle": spec.catch,
            "release_angle": spec.release,
        },
    )


def operating_point(lin: Linearization) -> tuple[np.ndarray, np.ndarray]:
    """``(x_op, y_op)``: the linearisation's state and the outputs there."""
    return lin.x0, lin.C @ lin.x0 + lin.D @ lin.u0


def observer_feedback(
    lin: Linearization,
    *,
    K: np.ndarray,
    L: np.ndarray,
    u_max: float,
    model: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    dt: float | None = None,
    form: str = "predictor",
    Ci: np.ndarray | None = None,
    delay: int = 0,
) -> ObserverFeedback:
    """State feedback on an observer about ``lin``'s operating point.

    The law runs on ``lin``'s own sampled model, or on ``model = (A, B, C)`` at ``dt`` (a
    Tustin model of a continuous ``lin``, say); ``delay``: the readings' age in samples, the
    estimate predicted across it (:class:`~controllers.observer.ObserverFeedback`).
    """
    a, b, c = (lin.A, lin.B, lin.C) if model is None else model
    dt = lin.dt if dt is None else dt
    if dt is None:
        raise InputError("a continuous linearisation needs dt (and its discrete model)")
    x_op, y_op = operating_point(lin)
    return ObserverFeedback(
        A=a,
        B=b,
        C=c,
        K=K,
        L=L,
        dt=dt,
        x_op=x_op,
        y_op=y_op,
        u_op=lin.u0,
        signals=lin.signals,
        u_max=u_max,
        form=form,
        Ci=Ci,
        delay=delay,
    )


def observer_poles(a: np.ndarray, l_gain: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The eigenvalues of ``A − L·C``."""
    return np.linalg.eigvals(a - l_gain @ c)


__all__ = [
    "Design",
    "designs_for",
    "observer_feedback",
    "observer_poles",
    "operating_point",
    "runnable_law",
]

"""What only DFKI's pendubot has: its MJCF against DFKI's own equations (written here in
numpy from their published M, C, G, independent of the twin's sympy), the rotor inertia and
the link inertias below m·r² carried by armatures and tendons, the smooth dry friction the
runner applies, and the exact or 12-bit sensing."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from controllers.pid import PID, OutputPID
from pendsim import rigs
from pendsim.declarations import Sensing
from pendsim.designs import runnable_law
from pendsim.mjstate import StateMap
from pendsim.simulate import Runs, simulate, simulate_batch

RIG = rigs.get("dfki_pendubot")
P = RIG.Params()
# MuJoCo against the equations: both are exact in double precision but for the 1e-12 kg·m²
# floor a body needs about each axis (a point-mass link in the deficit cases): below 1e-9 of
# the accelerations (measured 2e-16 nominal, 3e-11 with the floor)
QACC_RTOL = 1e-9


def dfki_qacc(p, q, qd, tau):
    """DFKI's M(q)·q̈ + C(q, q̇)·q̇ = G(q) + (τ, 0) − F(q̇), solved for q̈ (their plant)."""
    q1, q2 = q
    w1, w2 = qd
    s2 = math.sin(q2)
    h = p.m2 * p.l1 * p.r2 * s2
    coriolis = np.array([-2 * h * w2 * w1 - h * w2 * w2, h * w1 * w1])
    gravity = np.array(
        [
            -p.m1 * p.g * p.r1 * math.sin(q1)
            - p.m2 * p.g * (p.l1 * math.sin(q1) + p.r2 * math.sin(q1 + q2)),
            -p.m2 * p.g * p.r2 * math.sin(q1 + q2),
        ]
    )
    friction = np.array(
        [
            p.b1 * w1 + p.cf1 * math.atan(100 * w1),
            p.b2 * w2 + p.cf2 * math.atan(100 * w2),
        ]
    )
    return np.linalg.solve(_mass(p, q2), gravity + np.array([tau, 0.0]) - coriolis - friction)


# the leaderboard's model levels at their ends, each alone, and nominal
LEVELS = [
    {},
    {"Ir": 1e-4},
    {"r1": P.r1 * 1.25},  # m1·r1 ×1.25: link 1 below m1·r1²
    {"I1": P.I1 * 0.75},
    {"r2": P.r2 * 1.25},  # m2·r2 ×1.25: link 2 far below m2·r2²
    {"m2": P.m2 * 1.25},  # just below
    {"I2": P.I2 * 0.75},
    {"b1": -0.1, "b2": 0.1},
]


@pytest.mark.parametrize("changes", LEVELS, ids=lambda c: ",".join(c) or "nominal")
def test_mujoco_accelerations_are_dfkis_equations(changes):
    params = P.replace(**changes)
    model = RIG.build_model(params)
    data = mujoco.MjData(model)
    names = StateMap.of(model)
    twin = RIG.analytic_model(params)
    rng = np.random.default_rng(7)
    for _ in range(20):
        x = np.concatenate([rng.uniform(-math.pi, math.pi, 2), rng.uniform(-6, 6, 2)])
        tau = rng.uniform(-6, 6)
        names.set(data, x, [tau])
        mujoco.mj_forward(model, data)
        expected = dfki_qacc(params, x[:2], x[2:], tau)
        scale = np.max(np.abs(expected))
        np.testing.assert_allclose(data.qacc, expected, rtol=0, atol=QACC_RTOL * scale)
        np.testing.assert_allclose(twin.f(x, tau)[2:], expected, rtol=0, atol=QACC_RTOL * scale)


def test_the_rotor_loads_the_passive_joint_as_dfkis_plant_says():
    # (gr² + 1)·Ir on M11, −gr·Ir on M12 and gr²·Ir on M22 (not only the driven joint)
    with_rotor, without = (RIG.build_model(P.replace(Ir=ir)) for ir in (1e-4, 0.0))
    masses = []
    for model in (with_rotor, without):
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        full = np.zeros((2, 2))
        mujoco.mj_fullM(model, data, full)
        masses.append(full)
    gr = P.gr
    expected = 1e-4 * np.array([[gr**2 + 1, -gr], [-gr, gr**2]])
    np.testing.assert_allclose(masses[0] - masses[1], expected, rtol=1e-12, atol=1e-15)


def test_a_free_swing_integrates_as_dfkis_equations():
    # MuJoCo's RK4 at 2 ms against scipy's DOP853 on the equations above, 2 s of a free
    # swing from a large release: within twice RK4's own error, estimated from the same run
    # at 1 ms (Richardson: the 2 ms error is 16/15 of their difference), plus 1e-9
    x0 = np.array([2.0, -1.0, 0.0, 1.0])

    def mujoco_run(timestep: float) -> np.ndarray:
        model = RIG.build_model()
        model.opt.timestep = timestep
        data = mujoco.MjData(model)
        StateMap.of(model).set(data, x0, [0.0])
        mujoco.mj_step(model, data, round(2.0 / timestep))
        return np.concatenate([data.qpos, data.qvel])

    coarse, fine = mujoco_run(2e-3), mujoco_run(1e-3)
    exact = solve_ivp(
        lambda _t, x: np.concatenate([x[2:], dfki_qacc(P, x[:2], x[2:], 0.0)]),
        (0.0, 2.0),
        x0,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
    ).y[:, -1]
    rk4_error = 16 / 15 * np.abs(coarse - fine)
    assert np.all(np.abs(coarse - exact) <= 2 * rk4_error + 1e-9), (coarse - exact, rk4_error)


def test_the_runner_applies_dfkis_smooth_dry_friction():
    # cf·atan(100·q̇) on each joint, evaluated at each 2 ms sample and held over the step:
    # the same RK4 with that force held, on the equations above, from a spinning start
    params = P.replace(cf1=0.2, cf2=-0.1)
    model = RIG.physics_model(params)
    law = OutputPID(
        pid=PID(kp=0.0, ki=0.0, kd=0.0, tf=0.01, dt=RIG.control_period, u_max=6.0),
        output="shoulder_encoder",
        signals=RIG.signals,
        y_op=0.0,
    )
    x0 = np.array([0.5, 0.3, 2.0, -3.0])
    run = simulate(model, law, x0, duration=0.5)
    h = RIG.control_period
    x = x0.copy()
    frictionless = P.replace(cf1=0.0, cf2=0.0)

    def f(state, held):
        return np.concatenate([state[2:], dfki_qacc(frictionless, state[:2], state[2:], held)])

    for _ in range(round(0.5 / h)):
        force = -np.array([0.2 * math.atan(100 * x[2]), -0.1 * math.atan(100 * x[3])])

        def g(state, force=force):  # the held force through each stage's own M(q)
            push = np.linalg.solve(_mass(frictionless, state[1]), force)
            return f(state, 0.0) + np.concatenate([[0.0, 0.0], push])

        k1 = g(x)
        k2 = g(x + h / 2 * k1)
        k3 = g(x + h / 2 * k2)
        k4 = g(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    # the same scheme both ways; round-off only
    np.testing.assert_allclose(run.states[-1], x, rtol=1e-9, atol=1e-9)
    # and the friction acts: without it the run differs
    bare = simulate(RIG.physics_model(), law, x0, duration=0.5)
    assert np.max(np.abs(bare.states[-1] - run.states[-1])) > 1e-2


def _mass(p, q2):
    # DFKI's M(q), the rotor through the gear included
    c2 = math.cos(q2)
    m11 = p.I1 + p.I2 + p.m2 * p.l1**2 + 2 * p.m2 * p.l1 * p.r2 * c2 + (p.gr**2 + 1) * p.Ir
    m12 = p.I2 + p.m2 * p.l1 * p.r2 * c2 - p.gr * p.Ir
    return np.array([[m11, m12], [m12, p.I2 + p.gr**2 * p.Ir]])


def test_sensing_is_exact_by_default_and_12_bit_on_request():
    law = runnable_law(RIG, "lqr")
    assert law.signals.outputs == (
        "shoulder_encoder",
        "elbow_encoder",
        "shoulder_rate",
        "elbow_rate",
    )
    assert set(RIG.encoder_resolutions().values()) == {0.0}
    steps = RIG.encoder_resolutions(P.replace(encoder_bits=12))
    assert steps["shoulder_encoder"] == 2 * math.pi / 4096
    assert steps["shoulder_rate"] == 0.0  # the velocities are read as they are
    x0 = RIG.from_report((math.pi - 0.1, 0.1, 0.0, 0.0))
    for params, exact in ((P, True), (P.replace(encoder_bits=12), False)):
        model = RIG.physics_model(params)
        result = simulate_batch(Runs.of(model, x0[None]), law, duration=0.1, record=1)
        run = result.trajectory(0)
        read = run["shoulder_encoder"]
        if exact:
            np.testing.assert_array_equal(read, run["shoulder"])
            np.testing.assert_array_equal(run["elbow_rate"], run["elbow_dot"])
        else:
            step = 2 * math.pi / 4096
            np.testing.assert_allclose(read / step, np.rint(read / step), atol=1e-9)
            assert np.max(np.abs(read - run["shoulder"])) <= step / 2 + 1e-15


def test_the_filters_rate_noise_is_a_one_period_difference_of_12_bit_readings():
    # the designs read a rate as no better than the difference of two 12-bit readings one
    # period apart: measured here by rounding an arm turning at random rates (up to 10
    # rad/s, so each reading's rounding error is uniform on ±step/2 and independent of the
    # last) and differencing it. Over 40 000 differences σ is estimated to ~0.4 %
    # (1/√(2N)); 3 % leaves room.
    from pendsim.rigs.dfki_pendubot import designs

    dt = RIG.control_period
    step = RIG.encoder_resolutions(P.replace(encoder_bits=12))["shoulder_encoder"]
    assert step == designs.ENCODER_STEP
    angle = np.cumsum(np.random.default_rng(0).uniform(0.0, 10.0 * dt, 40_001))
    read = np.rint(angle / step) * step
    error = np.diff(read) / dt - np.diff(angle) / dt
    assert np.std(error) == pytest.approx(designs.RATE_NOISE, rel=0.03)


def test_lqg_filters_out_rate_noise_that_lqr_feeds_back():
    # the leaderboard's worst velocity noise, σ 0.5 rad/s on both rates, 8 runs from near
    # upright: lqr feeds the noise back at ~27 N·m per rad/s and shakes the arm beyond the
    # leaderboard's 1 rad/s rate tolerance; lqg's filter passes ~3 % of a rate reading
    # (its rate gains, 0.017–0.045) and holds the arm within a tenth of it (measured ~0.03)
    x0 = RIG.from_report((math.pi - 0.1, 0.1, 0.0, 0.0))
    noise = np.array([[0.0, 0.0, 0.5, 0.5]] * 8)
    rms = {}
    for name in ("lqr", "lqg"):
        runs = Runs.of(
            RIG.physics_model(), np.repeat(x0[None], 8, 0), noise_std=noise, seeds=range(8)
        )
        result = simulate_batch(runs, runnable_law(RIG, name), duration=4.0, record=1)
        assert set(result.status) == {"ran"}
        rates = []
        for i in range(8):
            run = result.trajectory(i)
            late = run["time"] > 2.0
            rates.append(
                np.sqrt(np.mean(run["shoulder_dot"][late] ** 2 + run["elbow_dot"][late] ** 2))
            )
        rms[name] = np.array(rates)
    assert np.all(rms["lqr"] > 1.0)
    assert np.all(rms["lqg"] < 0.1)


def test_the_age_of_late_readings_is_found_and_the_balance_holds_across_it():
    # Readings 30 ms (15 periods) old, from near upright: lqg alone feeds back a state
    # that old and falls (its loop with the delay has a pole outside the unit circle from 16
    # ms); under nmpc's reading age (the MPC's twin, the rates scored) the age is found from
    # lqg's own inputs and lqg, handed the readings predicted to the present, holds the arm
    # within the leaderboard's tolerance (0.35 rad, 1 rad/s) to the end.
    from controllers.age import ReadingAge

    aged = runnable_law(RIG, "nmpc")
    assert isinstance(aged, ReadingAge)
    assert aged.longest == 20
    assert aged.weights[:2].tolist() == [0.0, 0.0]
    assert np.all(aged.weights[2:] > 0)
    lqg = runnable_law(RIG, "lqg")
    x0 = RIG.from_report((math.pi - 0.1, 0.1, 0.0, 0.0))
    goal = RIG.from_report((math.pi, 0.0, 0.0, 0.0))
    tolerance = np.array([0.35, 0.35, 1.0, 1.0])
    held = {}
    for name, law in (("lqg", lqg), ("aged", dataclasses.replace(aged, law=lqg))):
        late = Sensing(delay_samples=15)
        end = simulate(RIG.physics_model(), law, x0, duration=4.0, sensing=late).states[-1]
        gap = np.abs(end - goal)
        gap[:2] = np.abs(np.angle(np.exp(1j * gap[:2])))
        held[name] = bool(np.all(gap <= tolerance))
    assert held == {"lqg": False, "aged": True}


def test_the_tracking_filter_leans_on_the_angles_where_the_rates_are_noisy():
    # along the fast plan, the Kalman gain from a rate reading to the rate estimate. A rate
    # read exactly (rate_noise 0) all but replaces the prediction: above 0.99 (the exact
    # angles carry a share of the rate too). Read as the declared σ 0.31 rad/s: at the
    # start the prior spread s = START_SPREAD gives s²/(s² + σ²) (to 10 %: the angles share
    # it); after, a prediction that 0.5 N·m of input noise spreads by ~0.01 rad/s per
    # period, a gain of (0.01/0.31)² ~ 1e-3: below 1 %
    from pendsim.planning import read_plan
    from pendsim.rigs.dfki_pendubot.designs import RATE_NOISE
    from pendsim.tracking import START_SPREAD, tracking_along

    route = read_plan(RIG, "hanging-upright-fast")
    signals = runnable_law(RIG, "lqr").signals
    rates = [signals.estimates.index(n) for n in ("shoulder_dot", "elbow_dot")]
    readings = [signals.outputs.index(s) for s in ("shoulder_rate", "elbow_rate")]

    def rate_gains(tracking):
        filters = tracking_along(RIG, route, tracking=tracking).filters
        return np.abs(np.diagonal(filters[:, rates][:, :, readings], axis1=1, axis2=2))

    exact = rate_gains(dataclasses.replace(RIG.tracking, rate_noise=0.0))
    assert np.all((exact > 0.99) & (exact <= 1 + 1e-9))
    noisy = rate_gains(RIG.tracking)
    prior = START_SPREAD**2
    np.testing.assert_allclose(noisy[0], prior / (prior + RATE_NOISE**2), rtol=0.1)
    assert np.all(noisy[1:] < 0.01)


def test_the_filters_model_noise_is_a_tenth_of_the_fast_plans_peak_accelerations():
    # what a model 10 % off gives on each joint (designs.py): within a factor 1.5 of a
    # tenth of each joint's peak acceleration along the fast plan, differenced per period
    from pendsim.planning import read_plan
    from pendsim.rigs.dfki_pendubot.designs import MODEL_NOISE

    route = read_plan(RIG, "hanging-upright-fast")
    signals = runnable_law(RIG, "lqr").signals
    rates = [signals.estimates.index(n) for n in ("shoulder_dot", "elbow_dot")]
    peaks = np.max(np.abs(np.diff(route.states[:, rates], axis=0)), axis=0) / route.dt
    ratio = MODEL_NOISE / (0.1 * peaks)
    assert np.all((ratio > 1 / 1.5) & (ratio < 1.5)), peaks
    assert RIG.tracking.model_noise == MODEL_NOISE

"""controllers.laws: the law contract, batches equal to their members, the laws' own linear
models, the hysteresis switch and the energy pump. No MuJoCo here."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from controllers import PID, InputError, dkalman, dlqr, luenberger
from controllers.angles import wrap_angle
from controllers.exceptions import DimensionError
from controllers.laws import (
    LinearPlant,
    Signals,
    closed_loop_matrix,
    simulate_linear,
)
from controllers.observer import ObserverFeedback
from controllers.openloop import OpenLoop
from controllers.pid import OutputPID
from controllers.swingup import RATE_DEADBAND, CartPendulumPlant, EnergyPump
from controllers.switch import CatchRegion, HysteresisSwitch
from tests.conftest import assert_poles_match, assert_same_state, state_row, step_batch_and_each

BATCH = 7
# Eigenvalues of a 6×6 or 9×9 real matrix: backward stable, a few ulps of its norm.
EIG_TOL = 1e-9


def _plant(seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    # a discrete double integrator pair with a little coupling: 4 states, 1 input, 2 outputs
    dt = 0.01
    a = np.eye(4) + dt * np.eye(4, k=2)
    a[2, 1], a[3, 1] = 0.02 * (1 + seed), 0.05  # the second coordinate is unstable
    b = np.array([[0.0], [0.0], [dt], [-2 * dt]])
    c = np.eye(4)[:2]
    return a, b, c


SIGNALS = Signals(outputs=("y0", "y1"), inputs=("u",), estimates=("x0", "x1", "x2", "x3"))


def observer_law(form: str = "predictor", integral: bool = False) -> ObserverFeedback:
    a, b, c = _plant()
    ci = np.array([[1.0, 0.0, 0.0, 0.0]]) if integral else None
    if integral:
        a_aug = np.block([[a, np.zeros((4, 1))], [-0.01 * ci, np.eye(1)]])
        b_aug = np.vstack([b, [[0.0]]])
        k = dlqr(a_aug, b_aug, np.eye(5), [[1.0]], dt=0.01).K
    else:
        k = dlqr(a, b, np.eye(4), [[1.0]], dt=0.01).K
    if form == "current":
        l_gain = dkalman(a, b, c, [[1.0]], 0.1 * np.eye(2), dt=0.01).L_filter
    else:
        l_gain = luenberger(a, c, [0.5, 0.55, 0.6, 0.65])
    return ObserverFeedback(
        A=a,
        B=b,
        C=c,
        K=k,
        L=l_gain,
        dt=0.01,
        x_op=np.array([0.1, -0.2, 0.0, 0.0]),
        y_op=np.array([0.1, -0.2]),
        u_op=np.array([0.3]),
        signals=SIGNALS,
        u_max=2.0,
        form=form,
        Ci=ci,
    )


def pump_law() -> EnergyPump:
    return EnergyPump(
        plant=CartPendulumPlant(M=0.1, m=0.5, l=0.4, g=9.81, c_u=3.7, c_v=53.6),
        dt=0.001,
        u_max=12.0,
        signals=SIGNALS,
        x_output="y0",
        theta_output="y1",
    )


def switch_law() -> HysteresisSwitch:
    balance = observer_law("current", integral=True)
    balance = replace(balance, dt=0.001, x_op=np.zeros(4), y_op=np.zeros(2))
    region = CatchRegion(outputs=("y1",), center=(0.0,), catch=(0.2,), release=(0.5,), wrap=(True,))
    return HysteresisSwitch(first=pump_law(), second=balance, region=region)


LAWS = {
    "observer_predictor": lambda: observer_law("predictor"),
    "observer_current": lambda: observer_law("current"),
    "servo_current": lambda: observer_law("current", integral=True),
    "servo_predictor": lambda: observer_law("predictor", integral=True),
    # readings three samples old: the estimate predicted across the three inputs since
    "delayed_predictor": lambda: replace(observer_law("predictor"), delay=3),
    "delayed_servo": lambda: replace(observer_law("current", integral=True), delay=3),
    "pid": lambda: OutputPID(
        pid=PID(kp=-50.0, ki=-200.0, kd=-3.0, tf=0.002, dt=0.001, u_max=12.0),
        output="y1",
        signals=Signals(outputs=("y0", "y1"), inputs=("u",)),
    ),
    "open_loop": lambda: OpenLoop(
        dt=0.01, signals=Signals(("y0", "y1"), ("u",)), level=1.0, start=0.02, stop=0.05
    ),
    "pump": pump_law,
    "switch": switch_law,
}


def _readings(rng: np.random.Generator, n: int) -> np.ndarray:
    # angles spread over whole turns, so the switch sees both of its zones in one batch
    return np.column_stack([rng.uniform(-0.05, 0.05, n), rng.uniform(-4.0, 4.0, n)])


@pytest.mark.parametrize("name", list(LAWS))
def test_a_batch_step_is_its_members_single_steps_bit_for_bit(name):
    law = LAWS[name]()
    rng = np.random.default_rng(1)
    batch_state = law.initial_state(BATCH)
    singles = [law.initial_state() for _ in range(BATCH)]
    for _ in range(40):  # long enough for the switch to catch and release some members
        y = _readings(rng, BATCH)
        r = rng.uniform(-0.1, 0.1, BATCH)
        batch_state, u, estimate = step_batch_and_each(law, batch_state, singles, y, r)
        assert u.shape == (BATCH, 1)
        assert estimate.shape == (BATCH, len(law.signals.estimates))
    for i in range(BATCH):
        assert_same_state(state_row(batch_state, i), singles[i])


LINEAR = (
    "observer_predictor",
    "observer_current",
    "servo_current",
    "servo_predictor",
    "delayed_predictor",
    "delayed_servo",
    "pid",
)


@pytest.mark.parametrize("name", list(LAWS))
def test_a_law_declares_whether_it_is_linear(name):
    # Observer feedback and the PID are linear laws and say so; a schedule in time, the pump
    # and the switch are not. What a caller reads (no caller asks for the class).
    law = LAWS[name]()
    linear = law.linear()
    if name not in LINEAR:
        assert linear is None
        return
    assert linear.u_max == 2.0 if name != "pid" else linear.u_max == 12.0
    plant, feedback, estimator = (
        linear.design_model(),
        linear.state_feedback(),
        linear.estimator(),
    )
    if name == "pid":  # output feedback: no model, no state gain, nothing estimated
        assert (plant, feedback, estimator) == (None, None, None)
    else:
        np.testing.assert_array_equal(feedback.K, np.atleast_2d(law.K))
        assert (feedback.Ci is None) == ("servo" not in name)
        # the estimator alone holds the input at u_op whatever it reads
        state = estimator.initial_state()
        for y in ([0.3, -0.1], [-0.2, 0.4]):
            state, u, _ = estimator.step(state, np.array(y), 0.1)
            np.testing.assert_array_equal(u, law.u_op)


@pytest.mark.parametrize("name", LINEAR)
def test_one_runs_float_sample_is_the_laws_step_bit_for_bit(name):
    # What the runner steps one run with (the sample on Python floats) against the law's own
    # step on arrays: the same IEEE operations, so the same numbers, saturated samples too.
    law = LAWS[name]()
    sample = law.linear().sample()
    rng = np.random.default_rng(4)
    state, floats = law.initial_state(), law.initial_state().tolist()
    clipped = 0
    for _ in range(60):
        y = rng.uniform(-0.5, 0.5, 2) * np.array([1.0, 40.0])  # large enough to saturate
        r = float(rng.uniform(-0.1, 0.1))
        state, u, estimate = law.step(state, y, r)
        floats, u_floats, e_floats = sample.step_floats(floats, y.tolist(), r)
        np.testing.assert_array_equal(np.array(floats), state)
        np.testing.assert_array_equal(np.array(u_floats), u)
        np.testing.assert_array_equal(np.array(e_floats), estimate)
        clipped += abs(u[0]) == law.linear().u_max
    assert clipped > 5, "the comparison crossed the clip"


def test_an_affine_samples_code_is_kept_readable_and_pickles_as_data():
    import linecache
    import pickle
    import traceback

    law = observer_law("current", integral=True)
    sample = law.sample()
    source = sample.source(floats=True)
    assert source.startswith("def observer_feedback_floats(z0, z1, z2, z3, z4, y0, y1, r):")
    assert "if u0 > 2.0:" in source  # the clip, then the state's correction
    # a traceback points into the generated code, and shows its line
    try:
        sample.step_floats([0.0] * 5, ["not a reading", 0.0], 0.0)
    except TypeError:
        frame = traceback.extract_tb(__import__("sys").exc_info()[2])[-1]
    assert frame.filename.startswith("<pendsim observer_feedback_floats ")
    assert frame.line == linecache.getline(frame.filename, frame.lineno).strip()
    assert frame.line in source
    # pickled as its arrays (a Dask worker writes the code again) and the same law after
    again = pickle.loads(pickle.dumps(law))
    y, r = np.array([0.3, -0.4]), 0.05
    for got, want in zip(
        again.step(law.initial_state(), y, r), law.step(law.initial_state(), y, r), strict=True
    ):
        np.testing.assert_array_equal(got, want)


def test_the_switch_batch_really_mixed_its_modes():
    # the batch test above is only as strong as its mix of modes: check it had one
    law = switch_law()
    rng = np.random.default_rng(1)
    state, seen = law.initial_state(BATCH), set()
    for _ in range(40):
        state = law.step(state, _readings(rng, BATCH), rng.uniform(-0.1, 0.1, BATCH)).state
        seen.add(tuple(state.mode))
    modes = np.array(sorted(seen))
    assert modes.min() == 0
    assert modes.max() == 1
    assert any(0 < sum(m) < BATCH for m in seen), "some step had both modes at once"


@pytest.mark.parametrize(
    "name", ["observer_predictor", "observer_current", "servo_current", "delayed_servo", "pid"]
)
def test_the_laws_linear_controller_is_its_step_without_saturation(name):
    # Small signals never reach u_max, so step and the linear system must agree to rounding.
    law = LAWS[name]()
    ctrl = law.linear_controller()
    rng = np.random.default_rng(2)
    state, z = law.initial_state(), np.zeros(ctrl.A.shape[0])
    for _ in range(50):
        y = ctrl.y_op + 1e-3 * rng.standard_normal(len(law.signals.outputs))
        r = ctrl.r_op + 1e-3 * rng.standard_normal()
        state, u, _ = law.step(state, y, r)
        inputs = np.concatenate([y - ctrl.y_op, [r - ctrl.r_op]])
        u_linear = ctrl.C @ z + ctrl.D @ inputs + ctrl.u_op
        z = ctrl.A @ z + ctrl.B @ inputs
        np.testing.assert_allclose(u, u_linear, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("form", ["predictor", "current"])
def test_loop_poles_are_the_controllers_and_the_observers(form):
    # Separation principle, through the law's own linear model: an independent check of
    # linear_controller (and of the law's estimator) against the gains' eigenvalues.
    law = observer_law(form)
    plant = law.design_model()
    loop = closed_loop_matrix(plant, law.linear_controller())
    a, b, c = plant.A, plant.B, plant.C
    observer = a - (a @ law.L if form == "current" else law.L) @ c
    expected = np.concatenate([np.linalg.eigvals(a - b @ law.K), np.linalg.eigvals(observer)])
    assert_poles_match(np.linalg.eigvals(loop), expected, EIG_TOL)


@pytest.mark.parametrize("form", ["predictor", "current"])
def test_a_delayed_laws_estimate_is_the_present_state_of_a_plant_read_that_late(form):
    # The law's model is the plant's, its readings d samples old: started on the plant's
    # true (delayed) state, its estimate fed back must be the plant's state now at every
    # sample, through the clipped inputs too (the start saturates the first ones). Errors
    # are rounding, carried through d-fold products of A (‖A‖ ≈ 1): 1e-12.
    d = 3
    law = replace(observer_law(form), delay=d)
    plant = law.design_model()
    x = plant.x_op + np.array([0.3, -0.4, 0.5, 0.2])
    past = [x]  # the plant at rest on no input before the start, d samples back
    for _ in range(d):
        past.insert(0, plant.x_op + np.linalg.solve(plant.A, past[0] - plant.x_op))
    state = law.seeded_state(x)
    clipped = 0
    for k in range(60):
        y = plant.C @ (past[k] - plant.x_op) + plant.y_op  # the readings d samples old
        state, u, estimate = law.step(state, y)
        np.testing.assert_allclose(estimate, past[k + d], rtol=0, atol=1e-12)
        clipped += int(abs(u[0] - plant.u_op[0]) >= law.u_max - plant.u_op[0] - 1e-12)
        past.append(plant.x_op + plant.A @ (past[-1] - plant.x_op) + plant.B @ (u - plant.u_op))
    assert clipped > 0, "the start saturates the input"


@pytest.mark.parametrize("form", ["predictor", "current"])
def test_a_delayed_law_on_a_plant_read_that_late_keeps_its_poles(form):
    # Separation with the delay matched: the loop of the law and a plant whose readings
    # lag d samples has the controller's and the observer's poles; the rest are the delay
    # line's and the kept inputs', at 0 (a defective eigenvalue, found within
    # (ε·‖M‖)^(1/(d+1)) ≈ 1e-3 of it, so checked apart).
    d = 3
    law = replace(observer_law(form), delay=d)
    plant = law.design_model()
    a, b, c = plant.A, plant.B, plant.C
    n, p = a.shape[0], c.shape[0]
    late_a = np.zeros((n + p * d, n + p * d))
    late_a[:n, :n], late_a[n : n + p, :n] = a, c
    late_a[n + p :, n : n + p * (d - 1)] = np.eye(p * (d - 1))
    late = LinearPlant(
        A=late_a,
        B=np.vstack([b, np.zeros((p * d, 1))]),
        C=np.hstack([np.zeros((p, n + p * (d - 1))), np.eye(p)]),
        dt=plant.dt,
        x_op=np.concatenate([plant.x_op, np.zeros(p * d)]),
        y_op=plant.y_op,
        u_op=plant.u_op,
    )
    poles = np.linalg.eigvals(closed_loop_matrix(late, law.linear_controller()))
    observer = a - (a @ law.L if form == "current" else law.L) @ c
    expected = np.concatenate([np.linalg.eigvals(a - b @ law.K), np.linalg.eigvals(observer)])
    nonzero = np.sort_complex(poles[np.abs(poles) > 1e-2])
    assert_poles_match(nonzero, expected, EIG_TOL)
    assert np.all(np.abs(np.sort(np.abs(poles))[: len(poles) - len(expected)]) < 1e-2)


def test_simulate_linear_returns_to_the_operating_point():
    law = observer_law("predictor")
    plant = law.design_model()
    start = plant.x_op + np.array([0.05, 0.0, 0.0, 0.0])
    states = simulate_linear(law, plant, start, 800)
    assert states.shape == (800, 4)
    np.testing.assert_allclose(states[0], start)
    # slowest closed-loop pole |z| ≈ 0.99 per 10 ms: 800 samples shrink 0.05 below 1e-3
    assert np.max(np.abs(states[-1] - plant.x_op)) < 1e-3


@pytest.mark.parametrize(
    "name", ["observer_predictor", "servo_current", "delayed_predictor", "delayed_servo", "pump"]
)
def test_seeded_state_predicts_what_it_was_seeded_with(name):
    law = LAWS[name]()
    estimate = np.array([0.01, 0.3, -0.2, 1.5])
    np.testing.assert_allclose(law.prediction(law.seeded_state(estimate)), estimate, atol=1e-15)
    batch = np.vstack([estimate, np.full(4, np.nan)])
    seeded = law.seeded_state(batch)
    fresh = law.prediction(law.initial_state(1))[0]
    got = law.prediction(seeded)
    np.testing.assert_allclose(got[0], estimate, atol=1e-15)
    np.testing.assert_array_equal(np.isnan(got[1]), np.isnan(fresh))  # unknown: a fresh start


def test_switch_catches_and_releases_with_hysteresis():
    law = switch_law()
    state = law.initial_state()
    modes = []
    for theta in (np.pi, 0.3, 0.15, 0.3, 0.45, 0.55, 0.3, 2 * np.pi + 0.1):
        state, u, _ = law.step(state, np.array([0.0, theta]))
        modes.append(int(state.mode))
        assert abs(u[0]) <= 12.0
    # swing until inside 0.2 rad, keep balancing out to 0.5 rad, swing again beyond it; an
    # encoder that counted a whole turn still reads as inside (wrapped)
    assert modes == [0, 0, 1, 1, 1, 0, 0, 1]


def test_switch_hands_the_estimate_over_without_a_jump():
    law = switch_law()
    state = law.initial_state()
    for theta in (0.9, 0.7, 0.5, 0.35):  # the pump tracks the pendulum coming up
        state = law.step(state, np.array([0.0, theta])).state
    handed = law.first.prediction(state.first)
    after = law.step(state, np.array([0.0, 0.1]))
    assert int(after.state.mode) == 1
    # The balance law started from the pump's prediction, then took this reading: its
    # estimate is the prediction plus its own correction, L·(y − C·x̂).
    l_gain, c = law.second.L, law.second.C
    expected = handed + l_gain @ (np.array([0.0, 0.1]) - c @ handed)
    np.testing.assert_allclose(after.estimate, expected, rtol=1e-12, atol=1e-15)


def test_energy_and_feedback_linearisation_closed_forms():
    plant = pump_law().plant
    assert plant.energy(0.0, 0.0) == 0.0
    assert plant.energy(np.pi, 0.0) == pytest.approx(-2 * 0.5 * 9.81 * 0.4, rel=1e-15)
    # hanging at rest (θ = π): F = M·a, u = (F + c_v·ẋ)/c_u
    assert plant.input_for_acceleration(2.0, np.pi, 0.0, 0.1) == pytest.approx(
        (0.1 * 2.0 + 53.6 * 0.1) / 3.7, rel=1e-12
    )


def _cart_pendulum(plant: CartPendulumPlant, x: np.ndarray, u: float) -> np.ndarray:
    # The point-mass cart-pole (θ from upright) with the drive F = c_u·u − c_v·ẋ:
    # (M+m)·ẍ + m·l·cos θ·θ̈ − m·l·sin θ·θ̇² = F and cos θ·ẍ + l·θ̈ − g·sin θ = 0.
    _, theta, xd, thd = x
    s, c = np.sin(theta), np.cos(theta)
    force = plant.c_u * u - plant.c_v * xd
    mass = np.array([[plant.M + plant.m, plant.m * plant.l * c], [c, plant.l]])
    rhs = np.array([force + plant.m * plant.l * s * thd**2, plant.g * s])
    xdd, thdd = np.linalg.solve(mass, rhs)
    return np.array([xd, thd, xdd, thdd])


@pytest.mark.slow
def test_pump_swings_a_hanging_pendulum_up_inside_its_travel():
    # The pump alone on the point-mass cart-pole (no MuJoCo): from hanging almost at rest it
    # must bring the energy from −2·m·g·l more than half way to the top within 15 s (on the
    # MuJoCo rig it arrives after about 21 s: test_cartpole) while the cart stays inside the
    # travel it was given (+10 % for the position loop's overshoot). RK4 at 1 ms is far below
    # the 15 rad/s position loop's time scale.
    law = pump_law()
    plant, h = law.plant, law.dt
    x = np.array([0.0, np.pi - 0.01, 0.0, 0.0])
    state, peak, cart = law.initial_state(), -np.inf, 0.0
    for _ in range(15000):
        state, u, _ = law.step(state, x[:2])
        u = float(u[0])
        k1 = _cart_pendulum(plant, x, u)
        k2 = _cart_pendulum(plant, x + h / 2 * k1, u)
        k3 = _cart_pendulum(plant, x + h / 2 * k2, u)
        k4 = _cart_pendulum(plant, x + h * k3, u)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        peak = max(peak, plant.energy(x[1], x[3]))
        cart = max(cart, abs(x[0]))
    e_down = -2 * plant.m * plant.g * plant.l
    assert peak > 0.5 * e_down, "more than half way to the upright energy"
    assert cart < 1.1 * law.travel


def _reference_pump_step(law: EnergyPump, state: tuple, y: list) -> tuple:
    # The pump's documented sample in plain Python floats: the tracking observer's correction
    # (gains 2ζω_o·h, ω_o²·h, ζ = 0.7), the weighted square-wave cart target held by the
    # position loop, the input for that acceleration, and the prediction of the next sample.
    def wrap(angle: float) -> float:  # into (−π, π]
        return math.pi - (math.pi - angle) % (2 * math.pi)

    def sign(v: float) -> float:
        return float((v > 0) - (v < 0))

    (x_p, th_p, xd_p, thd_p), last, primed = state
    outputs = law.signals.outputs
    x, theta = y[outputs.index(law.x_output)], wrap(y[outputs.index(law.theta_output)])
    h, bandwidth, plant = law.dt, law.observer_bandwidth, law.plant
    if primed:
        error_x, error_th = x - x_p, wrap(theta - th_p)
        x_c, th_c = x_p + 1.4 * bandwidth * h * error_x, wrap(th_p + 1.4 * bandwidth * h * error_th)
        xd_c, thd_c = xd_p + bandwidth**2 * h * error_x, thd_p + bandwidth**2 * h * error_th
    else:
        x_c, th_c, xd_c, thd_c = x, theta, 0.0, 0.0
    m, g, l = plant.m, plant.g, plant.l
    e_down = 2 * m * g * l
    energy = 0.5 * m * l * l * thd_c**2 + m * g * l * (math.cos(th_c) - 1.0)
    weight = min(max((-energy - law.energy_margin * e_down) / e_down, 0.0), 1.0)
    direction = sign(thd_c * math.cos(th_c)) if abs(thd_c) > RATE_DEADBAND else last
    target = law.travel * weight * direction
    a = min(max(law.kp_cart * (target - x_c) - law.kd_cart * xd_c, -law.a_max), law.a_max)
    s, c = math.sin(th_c), math.cos(th_c)
    force = (plant.M + m * s * s) * a + m * g * s * c - m * l * thd_c**2 * s
    u = min(max((force + plant.c_v * xd_c) / plant.c_u, -law.u_max), law.u_max)
    thdd = (g * s - a * c) / l
    predicted = (
        x_c + xd_c * h + 0.5 * a * h * h,
        th_c + thd_c * h + 0.5 * thdd * h * h,
        xd_c + a * h,
        thd_c + thdd * h,
    )
    return (predicted, direction, True), u, (x_c, th_c, xd_c, thd_c)


def test_a_batch_of_pumps_is_its_documented_sample_in_plain_python():
    # Three pumps swinging three point-mass cart-poles from near hanging (RK4 at 1 ms, as
    # above) for 0.6 s: every input and estimate is the plain-Python reference's, to the
    # rounding of a few transcendental functions and products in another order, carried
    # through the observer (1e-9 relative).
    law = pump_law()
    plant, h = law.plant, law.dt
    xs = [np.array([0.0, np.pi - d, 0.0, 0.0]) for d in (0.01, -0.02, 0.05)]
    batch = law.initial_state(3)
    reference = [((0.0, 0.0, 0.0, 0.0), 1.0, False) for _ in range(3)]
    pushed = set()
    for _ in range(600):
        y = np.array([x[:2] for x in xs])
        batch, u_batch, estimates = law.step(batch, y)
        for i in range(3):
            reference[i], u, estimate = _reference_pump_step(law, reference[i], y[i].tolist())
            assert u_batch[i, 0] == pytest.approx(u, rel=1e-9, abs=1e-9)
            np.testing.assert_allclose(estimates[i], estimate, rtol=1e-9, atol=1e-9)
            pushed.add(reference[i][1])
            ui = float(u_batch[i, 0])
            k1 = _cart_pendulum(plant, xs[i], ui)
            k2 = _cart_pendulum(plant, xs[i] + h / 2 * k1, ui)
            k3 = _cart_pendulum(plant, xs[i] + h / 2 * k2, ui)
            k4 = _cart_pendulum(plant, xs[i] + h * k3, ui)
            xs[i] = xs[i] + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert pushed == {-1.0, 1.0}  # both directions of the push were taken


def test_open_loop_schedule():
    law = LAWS["open_loop"]()
    state, out = law.initial_state(), []
    for _ in range(7):
        state, u, estimate = law.step(state, np.zeros(2))
        out.append(float(u[0]))
        assert estimate.shape == (0,)
    assert out == [0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0]  # level from 0.02 s until 0.05 s
    # a batch follows the same clock in every member: its samples' times, not its readings
    state, out = law.initial_state(3), []
    for _ in range(7):
        state, u, _ = law.step(state, np.ones((3, 2)))
        out.append(u[:, 0].tolist())
    assert out == [[level] * 3 for level in (0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0)]


def test_wrap_angle_keeps_shapes_and_lands_in_the_half_open_interval():
    angles = np.array([[-np.pi, np.pi, 3 * np.pi], [0.1, -7.0, 2 * np.pi]])
    wrapped = wrap_angle(angles)
    assert wrapped.shape == angles.shape
    assert np.all((wrapped > -np.pi) & (wrapped <= np.pi))
    np.testing.assert_allclose(np.cos(wrapped), np.cos(angles), atol=1e-15)


@pytest.mark.parametrize(
    ("make", "error", "message"),
    [
        (
            lambda: replace(observer_law(), signals=Signals(("y",), ("u",))),
            DimensionError,
            r"signals name 1 outputs, 1 inputs and 0 estimates; C, B and A make it 2, 1 and 4",
        ),
        (
            lambda: OutputPID(pid=LAWS["pid"]().pid, output="y9", signals=LAWS["pid"]().signals),
            InputError,
            r"output 'y9' is not read",
        ),
        (
            lambda: CatchRegion(
                outputs=("y1",), center=(0.0,), catch=(0.6,), release=(0.5,), wrap=(True,)
            ),
            InputError,
            r"need 0 < catch < release for hysteresis",
        ),
        (
            lambda: HysteresisSwitch(
                first=pump_law(), second=observer_law(), region=switch_law().region
            ),
            InputError,
            r"both laws need one period",
        ),
        (
            lambda: replace(observer_law(), delay=1.5),
            InputError,
            r"delay must be a whole number of samples >= 0; got 1.5",
        ),
        (
            lambda: observer_law().step(observer_law().initial_state(), np.zeros((2, 2, 2))),
            DimensionError,
            r"y must be \(p,\) or \(N, p\)",
        ),
    ],
)
def test_contract_errors_say_what_was_expected(make, error, message):
    with pytest.raises(error, match=message):
        make()

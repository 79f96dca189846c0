"""``cartpole``: its drive law and model against the report, and the report's designs holding
the nonlinear, sampled, saturated and quantised rig."""

from __future__ import annotations

from functools import cache

import mujoco
import numpy as np
import pytest

from controllers.angles import wrap_angle
from controllers.laws import simulate_linear
from pendsim import linearize_rig, rigs
from pendsim.designs import designs_for
from pendsim.mjstate import StateMap
from pendsim.simulate import Disturbance, saturated_samples, simulate
from tests.conftest import quantisation_bound, sampled_plant

RIG = rigs.get("cartpole")
# The actuator force is a product and a sum of O(10) numbers: a few ulps.
DRIVE_RTOL = 1e-13
COM_ATOL = 1e-14  # the kinematic chain of O(1) numbers
START = (0.05, 0.0, 0.05, 0.0)  # the report's (x, ẋ, θ, θ̇)
# Nonlinearity and the sampled model's differencing on top of the linear ℓ1 bound: the runs
# sit well inside it (measured 0.3–0.7 of it); this factor only absorbs the 0.05 m, 0.05 rad
# start's second-order terms.
BOUND_SLACK = 1.5


@cache
def _designs():
    return designs_for("cartpole")


def _force(model, xdot: float, volts: float) -> float:
    data = mujoco.MjData(model)
    data.joint("slider").qvel[0] = xdot
    data.actuator("motor").ctrl[0] = volts
    mujoco.mj_forward(model, data)
    return float(data.joint("slider").qfrc_actuator[0])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_drive_law_is_the_reports(seed):
    rng = np.random.default_rng(seed)
    p = RIG.Params().replace(Kb=0.0308 * rng.uniform(0.7, 1.3), B=3e-4 * rng.uniform(0.7, 1.3))
    model = RIG.build_model(p)
    c_u = p.Kp * (p.M + p.m) * p.r / (p.J + p.r**2)
    c_v = (p.R * p.B + p.Kp * p.Kb) * (p.M + p.m) / (p.J + p.r**2)
    for _ in range(5):
        v, xdot = rng.uniform(-12, 12), rng.uniform(-1, 1)
        assert _force(model, xdot, v) == pytest.approx(c_u * v - c_v * xdot, rel=DRIVE_RTOL)


def test_without_friction_and_back_emf_the_drive_is_a_pure_gain():
    p = RIG.Params(Kb=0.0, B=0.0)
    gain = p.Kp * (p.M + p.m) * p.r / (p.J + p.r**2)
    assert _force(RIG.build_model(p), 0.7, 3.0) == pytest.approx(3.0 * gain, rel=DRIVE_RTOL)


def test_the_pendulum_is_a_point_mass_at_the_tip():
    p = RIG.Params(l=0.5)
    model = RIG.build_model(p)
    assert model.body("pole").ipos[2] == pytest.approx(0.5)
    assert model.body_mass[1:].sum() == pytest.approx(p.M + p.m, rel=1e-15)
    data = mujoco.MjData(model)
    names = StateMap.of(model)
    rng = np.random.default_rng(7)
    for _ in range(20):
        x = np.array([rng.uniform(-0.1, 0.1), rng.uniform(-np.pi, np.pi), 0.0, 0.0])
        names.set(data, x)
        mujoco.mj_kinematics(model, data)
        pivot = data.body("pole").xpos
        bob = data.body("pole").xipos  # the report's (x + l·sin θ, l·cos θ) about the pivot
        np.testing.assert_allclose(
            [bob[0] - pivot[0] + x[0], bob[2] - pivot[2]],
            [x[0] + p.l * np.sin(x[1]), p.l * np.cos(x[1])],
            atol=COM_ATOL,
        )


def test_encoder_steps_are_the_reports():
    steps = RIG.encoder_resolutions(RIG.Params())
    assert steps["hinge_encoder"] == pytest.approx(2 * np.pi / 2400, rel=1e-12)  # 600 × 4
    assert steps["slider_encoder"] == pytest.approx(0.32 / 7400, rel=1e-12)  # 1850 × 4


def test_the_encoders_read_cart_and_angle_with_no_feedthrough():
    lin = linearize_rig(RIG)
    c_report = lin.C @ np.linalg.inv(RIG.report_map.matrix)  # on (x, ẋ, θ, θ̇)
    np.testing.assert_allclose(c_report, [[1, 0, 0, 0], [0, 0, 1, 0]], atol=1e-9)
    np.testing.assert_array_equal(lin.D, np.zeros((2, 1)))


def test_pid_loop_poles_are_the_plants_with_the_reports_controller():
    # The PID's poles come from the law's own linear model around the Tustin plant; they
    # must match python-control's feedback interconnection of the transfer function.
    import control

    design = _designs()["pid"]
    law = design.law
    plant = _designs()["lqg"].law.design_model()
    theta = law.signals.outputs.index("hinge_encoder")
    sys_p = control.ss(plant.A, plant.B, plant.C[theta : theta + 1], 0, law.dt)
    loop = control.feedback(control.ss(law.pid.transfer_function()) * sys_p, 1)
    expected = list(np.asarray(loop.poles()))
    for pole in design.closed_loop_poles:
        i = int(np.argmin([abs(e - pole) for e in expected]))
        # the cart's integrator (z = 1) is a double-ish cluster: 1e-6 there, rounding elsewhere
        assert abs(expected.pop(i) - pole) < 1e-6


DISTURBED = ["pole_placement", "lqr", "kalman", "lqg", "servo"]
SATURATING = {"lqr", "servo"}  # from the report's start these ask for the whole 12 V


@pytest.mark.slow
@pytest.mark.parametrize("design", DISTURBED)
def test_designs_hold_through_a_kick(design):
    p = RIG.Params()
    law = _designs()[design].law
    model = RIG.build_model()
    x0 = RIG.from_report(START)
    push = Disturbance(joint="hinge", time=4.0, value=0.05, duration=0.01)  # 0.5 mN·m·s
    run = simulate(model, law, x0, duration=7.0, disturbances=[push])
    calm = simulate(model, law, x0, duration=7.0)
    before = run["time"] < 4.0
    np.testing.assert_array_equal(run.data[before], calm.data[before])  # nothing else moved
    assert not np.array_equal(run.data[~before], calm.data[~before]), "the kick acted"
    # Held: 2 s after the kick every state is back within what encoder rounding alone can
    # keep it from (the linearised loop's ℓ1 bound) plus what is left of the start's
    # transient on the linear loop (the Kalman designs' slow position mode, ~0.2 /s, still
    # carries a third of the 5 cm start at 6 s); the cart never at a stop.
    late = run["time"] >= 6.0
    linear = simulate_linear(law, sampled_plant("cartpole", law.dt), x0, len(run["time"]))
    transient = np.max(np.abs(linear[late] - law.x_op), axis=0)
    bound = BOUND_SLACK * quantisation_bound("cartpole", law) + transient
    deviation = np.max(np.abs(run.states[late] - law.x_op), axis=0)
    assert np.all(deviation <= bound), (deviation, bound)
    assert np.max(np.abs(run["slider"])) < p.travel / 2
    # The LQR and the servo ask for the whole 12 V right after the start (for 51 and 80 ms);
    # the slower placement, the Kalman filter's LQR and the LQG servo never do.
    at_limit = saturated_samples(run, p.u_max)
    if design in SATURATING:
        assert at_limit.size > 0
        assert run["time"][at_limit].max() < 0.1
    else:
        assert at_limit.size == 0


@pytest.mark.slow
def test_servo_tracks_a_step_with_zero_steady_state_error():
    p = RIG.Params()
    law = _designs()["servo"].law
    start = RIG.from_report([0.1, 0.0, -0.05, 0.1])  # the report's servo experiment
    run = simulate(RIG.build_model(), law, start, duration=12.0, reference=-0.15)
    last = run["time"] >= 8.0
    error = run["slider"][last] + 0.15
    # The integrator removes the mean error: within two counts of the 43 µm linear encoder;
    # the excursions stay inside the quantisation bound of the loop.
    count = RIG.encoder_resolutions(p)["slider_encoder"]
    assert abs(np.mean(error)) < 2 * count
    bound = BOUND_SLACK * quantisation_bound("cartpole", law)
    assert np.max(np.abs(error)) < bound[0]
    assert np.max(np.abs(run["slider"])) < p.travel / 2


@pytest.mark.parametrize(
    ("design", "settle"),
    [("observer", 2.0), pytest.param("kalman", 15.0, marks=pytest.mark.slow)],
)
def test_estimates_converge_to_the_true_state(design, settle):
    # The estimate starts at the operating point, the rig 0.05 m and 0.05 rad away. The
    # Luenberger observer's slowest poles are −6.6 /s (e^−13 by 2 s); the Kalman filter's
    # position mode, from the report's noise model, decays at about 0.2 /s (e^−3 by 15 s).
    law = _designs()[design].law
    run = simulate(RIG.build_model(), law, RIG.from_report(START), duration=settle + 1.0)
    steps = RIG.encoder_resolutions(RIG.Params())
    late = run["time"] >= settle
    error = {s: np.abs(run[f"{s}_hat"] - run[s]) for s in RIG.joint_names}
    assert np.max(error["slider"][late]) < 0.1 * error["slider"][0]
    assert np.max(error["hinge"][late]) < steps["hinge_encoder"]  # within one count
    for rate in ("slider_dot", "hinge_dot"):
        assert np.max(np.abs(run[f"{rate}_hat"] - run[rate])[late]) < 0.05, rate


def test_pid_holds_the_angle_while_the_cart_drifts():
    law = _designs()["pid"].law
    run = simulate(RIG.build_model(), law, RIG.from_report(START), duration=4.0)
    held = run["time"] >= 0.5
    # The PID sees only θ: it holds the pole within 4 counts of 2.6 mrad while the cart,
    # which it does not control, drifts; over 4 s the cart stays off the stops.
    step = RIG.encoder_resolutions(RIG.Params())["hinge_encoder"]
    assert np.max(np.abs(run["hinge"][held])) < 4 * step
    assert np.max(np.abs(run["slider"])) < RIG.Params().travel / 2


@pytest.mark.slow
def test_energy_swingup_then_lqg_catches_inside_the_rail():
    p = RIG.Params()
    law = _designs()["swingup_energy"].law
    run = simulate(RIG.build_model(), law, [0.0, np.pi, 0.0, 0.0], duration=30.0)
    upright = wrap_angle(run["hinge"])
    catch = law.region.catch[0]
    caught = np.abs(upright) < catch
    assert caught.any(), "never reached the catch region"
    t_catch = run["time"][np.argmax(caught)]
    swinging = run["time"] < t_catch
    pump = law.first
    # While swinging the cart stays near the pump's ±0.045 m (+10 % for the position loop's
    # overshoot); afterwards the LQG servo keeps it inside the ±0.16 m rail and holds the
    # pole inside its quantisation bound over the last 3 s.
    assert np.max(np.abs(run["slider"][swinging])) < 1.1 * pump.travel
    assert np.max(np.abs(run["slider"])) < p.travel / 2
    bound = BOUND_SLACK * quantisation_bound("cartpole", law.second)
    assert np.max(np.abs(upright[run["time"] >= 27.0])) < bound[1]
    assert 15.0 < t_catch < 25.0  # the energy law needs about 21–23 s on this rail

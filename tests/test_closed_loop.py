"""Documented designs holding the nonlinear MuJoCo rigs, sampled, saturated and quantised."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

from pendsim import systems
from pendsim.designs import designs_for
from pendsim.simulate import Disturbance, Sensing, simulate

# The thesis's mean absolute estimation errors on its rig (spec §3), rad.
THESIS_ESTIMATION_ERROR = {"link 1": 0.0038, "link 2": 0.0034}


@cache
def _designs(system: str):
    return designs_for(system)


def _unam_start(deviation_deg: float) -> np.ndarray:
    module = systems.unam_double_pendulum
    return module.from_report([np.pi + np.radians(deviation_deg), 0.0, np.pi, 0.0])


@pytest.mark.slow
def test_unam_digital_pole_placement_with_observer_balances_from_minus_5_degrees():
    module = systems.unam_double_pendulum
    law = _designs(module.NAME)["pole_placement_digital"].law
    run = simulate(module.build_model(), law, _unam_start(-5.0), duration=10.0)
    report = run.states @ module.RIG.report_map.matrix.T
    settled = run["time"] >= 5.0
    # "holds": both links within 1° of upright from 5 s on, the voltage inside ±24 V
    assert np.max(np.abs(report[settled, 0] - np.pi)) < np.radians(1.0)
    assert np.max(np.abs(report[settled, 2] - np.pi)) < np.radians(1.0)
    assert np.max(np.abs(run["u"])) <= module.Params().u_max
    # Estimation error of the measured angles: the 0.3° encoders alone give a uniform
    # rounding error of mean |e| = step/4 ≈ 0.0013 rad; the thesis's rig (noise, friction it
    # does not model) reports 0.0034–0.0038 rad. Same size: above half the rounding error
    # (the observer filters a little) and below twice the thesis's figure.
    step = module.encoder_resolutions(module.Params())["shoulder_encoder"]
    late = run["time"] >= 1.0
    errors = {
        "link 1": np.mean(np.abs(run["shoulder_hat"] - run["shoulder"])[late]),
        "link 2": np.mean(np.abs(run["elbow_hat"] - run["elbow"])[late]),
    }
    for link, error in errors.items():
        assert step / 8 < error < 2 * THESIS_ESTIMATION_ERROR[link], link


CARTPOLE_START = (0.05, 0.0, 0.05, 0.0)  # the report's (x, ẋ, θ, θ̇)


@pytest.mark.slow
@pytest.mark.parametrize("design", ["pole_placement", "lqr", "kalman", "lqg", "servo"])
def test_cartpole_designs_hold_through_a_disturbance(design):
    module = systems.cartpole
    law = _designs(module.NAME)[design].law
    push = Disturbance(joint="hinge", time=4.0, value=0.05, duration=0.01)  # 0.5 mN·m·s kick
    run = simulate(
        module.build_model(),
        law,
        module.from_report(CARTPOLE_START),
        duration=8.0,
        disturbances=[push],
    )
    last = run["time"] >= 6.0
    # holds: pole within 0.02 rad of upright 2 s after the kick, the cart inside its travel
    # (never touching the ±0.16 m stops), the voltage inside ±12 V
    assert np.max(np.abs(run["hinge"][last])) < 0.02
    assert np.max(np.abs(run["slider"])) < module.Params().travel / 2
    assert np.max(np.abs(run["u"])) <= module.Params().u_max
    kicked = (run["time"] > 4.0) & (run["time"] < 4.5)
    assert np.max(np.abs(run["hinge"][kicked])) > 1e-3, "the disturbance did act"


@pytest.mark.slow
def test_cartpole_servo_tracks_a_step_with_zero_steady_state_error():
    module = systems.cartpole
    law = _designs(module.NAME)["servo"].law
    start = module.from_report([0.1, 0.0, -0.05, 0.1])  # the report's servo experiment
    run = simulate(module.build_model(), law, start, duration=12.0, reference=-0.15)
    last = run["time"] >= 8.0
    error = run["slider"][last] + 0.15
    # The integrator removes the mean error; the 43 µm linear encoder leaves a small limit
    # cycle. Mean within two counts, excursions within 2 mm, never at the stops.
    count = module.encoder_resolutions(module.Params())["slider_encoder"]
    assert abs(np.mean(error)) < 2 * count
    assert np.max(np.abs(error)) < 2e-3
    assert np.max(np.abs(run["slider"])) < module.Params().travel / 2


@pytest.mark.slow
@pytest.mark.parametrize(("design", "settle"), [("observer", 2.0), ("kalman", 15.0)])
def test_cartpole_estimates_converge_to_the_true_state(design, settle):
    # The estimate starts at the operating point, the rig 0.05 m and 0.05 rad away. The
    # Luenberger observer's slowest poles are −6.6 /s (settled by 2 s); the Kalman filter's
    # position mode, from the report's noise model, decays at about 0.2 /s (e^−3 by 15 s).
    module = systems.cartpole
    law = _designs(module.NAME)[design].law
    run = simulate(
        module.build_model(), law, module.from_report(CARTPOLE_START), duration=settle + 1.0
    )
    steps = module.encoder_resolutions(module.Params())
    late = run["time"] >= settle
    error = {s: np.abs(run[f"{s}_hat"] - run[s]) for s in module.RIG.joint_names}
    assert np.max(error["slider"][late]) < 0.1 * error["slider"][0]
    assert np.max(error["hinge"][late]) < steps["hinge_encoder"]  # within one count
    for rate in ("slider_dot", "hinge_dot"):
        assert np.max(np.abs(run[f"{rate}_hat"] - run[rate])[late]) < 0.05, rate


@pytest.mark.slow
def test_double_cartpole_lqr_with_observer_balances():
    module = systems.double_cartpole
    law = _designs(module.NAME)["lqr"].law
    start = module.from_report([0.0, 0.05, 0.05, 0.0, 0.0, 0.0])
    run = simulate(module.build_model(), law, start, duration=8.0)
    report = run.states @ module.RIG.report_map.matrix.T
    last = run["time"] >= 6.0
    assert np.max(np.abs(report[last, 1:3])) < 0.01  # both poles within 0.01 rad of upright
    assert np.max(np.abs(run["slider"])) < module.Params().travel / 2
    assert np.max(np.abs(run["u"])) <= module.Params().u_max


@pytest.mark.slow
def test_linear_and_nonlinear_closed_loops_agree_for_small_deviations():
    module = systems.unam_double_pendulum
    law = _designs(module.NAME)["pole_placement_digital"].law
    deviation = np.radians(-0.5)
    x0 = _unam_start(np.degrees(deviation))
    run = simulate(module.build_model(), law, x0, duration=3.0, sensing=Sensing(quantize=False))
    # the same law on the linear sampled model
    x, state, linear = x0 - law.x_op, law.initial_state(), []
    for _ in range(len(run["time"])):
        linear.append(x + law.x_op)
        state, u, _ = law.step(state, law.C @ x + law.y_op, 0.0)
        x = law.A @ x + law.B @ (u - law.u_op)
    linear = np.array(linear)
    # Second-order terms (sin θ ≈ θ − θ³/6, products of rates) are relative size ~|δ| = 0.009;
    # allow 5 %, and check the deviation is not trivially zero.
    gap = np.max(np.abs(run.states - linear))
    assert gap < 0.05 * np.max(np.abs(linear - law.x_op))
    assert np.max(np.abs(linear - law.x_op)) > 0.5 * abs(deviation)


def test_same_seed_same_trajectory_bit_for_bit():
    module = systems.unam_double_pendulum
    law = _designs(module.NAME)["pole_placement_digital"].law
    noisy = Sensing(noise_std=0.001, delay_samples=1)
    runs = [
        simulate(
            module.build_model(), law, _unam_start(-2.0), duration=0.5, sensing=noisy, seed=seed
        )
        for seed in (4, 4, 5)
    ]
    np.testing.assert_array_equal(runs[0].data, runs[1].data)
    assert not np.array_equal(runs[0].data, runs[2].data)


def test_runner_rejects_bad_arguments():
    module = systems.unam_double_pendulum
    law = _designs(module.NAME)["pole_placement_digital"].law
    with pytest.raises(ValueError, match=r"duration must be a positive number of seconds"):
        simulate(module.build_model(), law, _unam_start(0.0), duration=-1.0)
    with pytest.raises(ValueError, match=r"delay_samples must be a whole number >= 0"):
        Sensing(delay_samples=-1)
    with pytest.raises(KeyError, match=r"no column 'theta'"):
        simulate(module.build_model(), law, _unam_start(0.0), duration=0.01)["theta"]


def test_designs_put_the_documented_poles():
    unam = _designs("unam_double_pendulum")
    for name, poles in (
        ("pole_placement", (-5 + 1j, -5 - 1j, -14, -15)),
        ("observer", (-95, -96, -97, -98)),
    ):
        got = list(unam[name].closed_loop_poles)
        for p in poles:  # nearest neighbour
            i = int(np.argmin([abs(g - p) for g in got]))
            assert abs(got.pop(i) - p) < 1e-6 * abs(p)
    dt = systems.unam_double_pendulum.RIG.control_period
    digital = unam["pole_placement_digital"].closed_loop_poles
    for p in np.exp(np.array([-5 + 1j, -5 - 1j, -14, -15]) * dt):
        assert np.min(np.abs(digital - p)) < 1e-9
    cart = _designs("cartpole")
    assert cart["servo"].state_names[-1] == "integral"
    assert cart["kalman"].L_filter is not None
    np.testing.assert_allclose(
        cart["kalman"].L, cart["kalman"].law.A @ cart["kalman"].L_filter, rtol=1e-10
    )


@pytest.mark.slow
def test_cartpole_pid_holds_the_angle():
    module = systems.cartpole
    law = _designs(module.NAME)["pid"].law
    run = simulate(module.build_model(), law, module.from_report(CARTPOLE_START), duration=4.0)
    held = run["time"] >= 0.5
    # The PID sees only θ: it holds the pole upright (within 4 counts of 2.6 mrad) while the
    # cart, which it does not control, drifts; over 4 s the cart stays off the stops.
    assert np.max(np.abs(run["hinge"][held])) < 4 * 2 * np.pi / 2400
    assert np.max(np.abs(run["slider"])) < module.Params().travel / 2


@pytest.mark.slow
def test_cartpole_swingup_then_lqg_catches_inside_the_rail():
    module = systems.cartpole
    law = _designs(module.NAME)["swingup"].law
    run = simulate(module.build_model(), law, [0.0, np.pi, 0.0, 0.0], duration=30.0)
    upright = np.pi - np.mod(np.pi - run["hinge"], 2 * np.pi)  # angle from upright, wrapped
    caught = np.abs(upright) < law.catch_angle
    assert caught.any(), "never reached the catch region"
    t_catch = run["time"][np.argmax(caught)]
    swinging = run["time"] < t_catch
    # While swinging, the cart stays near the report's ±0.045 m (+10 % for the position
    # loop's overshoot); afterwards the LQG servo keeps it inside the ±0.16 m rail and holds
    # the pole within 0.02 rad over the last 3 s.
    assert np.max(np.abs(run["slider"][swinging])) < 1.1 * law.travel
    assert np.max(np.abs(run["slider"])) < module.Params().travel / 2
    assert np.max(np.abs(upright[run["time"] >= 27.0])) < 0.02
    assert np.max(np.abs(run["u"])) <= module.Params().u_max


def test_disturbance_on_an_unknown_joint_is_refused():
    module = systems.unam_double_pendulum
    law = _designs(module.NAME)["pole_placement_digital"].law
    with pytest.raises(ValueError, match=r"disturbances name unknown joints \['wrist'\]"):
        simulate(
            module.build_model(),
            law,
            _unam_start(0.0),
            duration=0.1,
            disturbances=[Disturbance("wrist", 0.0, 1.0)],
        )

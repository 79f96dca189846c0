"""pendsim.simulate, the sampled-data runner: what the law is shown (rounding, noise, delay),
what it drives, disturbances, determinism and its refusals. Each rig's designs holding it are
in tests/rigs/."""

from __future__ import annotations

from functools import cache

import mujoco
import numpy as np
import pytest
from scipy.linalg import expm

from controllers.laws import Signals
from controllers.openloop import OpenLoop
from pendsim import linearize_rig, rigs
from pendsim.designs import designs_for
from pendsim.errors import InputError
from pendsim.simulate import Disturbance, Sensing, simulate

UNAM = rigs.get("unam_double_pendulum")
CART = rigs.get("cartpole")


@cache
def _law(system: str, design: str):
    return designs_for(system)[design].law


def _unam_start(deviation_deg: float) -> np.ndarray:
    return UNAM.from_report([np.pi + np.radians(deviation_deg), 0.0, np.pi, 0.0])


def _sensor_columns(run, sensors):
    return np.column_stack([run[s] for s in sensors])


def test_readings_are_whole_encoder_counts_of_the_true_position():
    law = _law("unam_double_pendulum", "pole_placement_digital")
    run = simulate(UNAM.build_model(), law, _unam_start(-2.0), duration=0.5)
    steps = UNAM.encoder_resolutions(UNAM.Params())
    for joint in UNAM.joints:
        counts = run[joint.sensor] / steps[joint.sensor]
        np.testing.assert_allclose(counts, np.round(counts), rtol=0, atol=1e-9)
        # rounding to the nearest count: never more than half a count from the truth
        assert np.max(np.abs(run[joint.sensor] - run[joint.name])) <= steps[joint.sensor] / 2


def test_noise_has_the_standard_deviation_asked_for():
    # With rounding off, the reading is the truth plus N(0, σ²); over 2001 samples the sample
    # standard deviation is within 3·σ/√(2·2000) ≈ 5 % of σ (3 standard errors).
    law = _law("unam_double_pendulum", "pole_placement_digital")
    sigma = (2e-3, 5e-3)
    run = simulate(
        UNAM.build_model(),
        law,
        _unam_start(0.0),
        duration=10.0,
        sensing=Sensing(quantize=False, noise_std=sigma),
        seed=3,
    )
    for joint, s in zip(UNAM.joints, sigma, strict=True):
        noise = run[joint.sensor] - run[joint.name]
        assert np.std(noise, ddof=1) == pytest.approx(s, rel=0.05)
        assert abs(np.mean(noise)) < 3 * s / np.sqrt(len(noise))


def test_delay_shows_the_law_readings_whole_samples_late():
    law = _law("unam_double_pendulum", "pole_placement_digital")
    model = UNAM.build_model()
    run = simulate(
        model,
        law,
        _unam_start(-2.0),
        duration=0.3,
        sensing=Sensing(quantize=False, delay_samples=3),
    )
    truth = np.column_stack([run[j] for j in UNAM.joint_names])
    shown = _sensor_columns(run, UNAM.sensors)
    np.testing.assert_array_equal(shown[3:], truth[:-3])  # jointpos sensors: the joint angles
    np.testing.assert_array_equal(shown[:3], np.repeat(truth[:1], 3, axis=0))  # held at first


def test_the_input_is_clipped_to_the_actuators_range_and_held_between_samples():
    limit = UNAM.Params().u_max
    law = OpenLoop(dt=UNAM.control_period, signals=UNAM.signals, level=30.0)
    run = simulate(UNAM.build_model(), law, _unam_start(0.0), duration=0.05)
    np.testing.assert_array_equal(run["u_cmd"], 30.0)  # what the law asked
    np.testing.assert_array_equal(run["u"], limit)  # what the motor got


def test_a_disturbance_delivers_its_impulse_to_its_joint():
    # Open loop, no input: the kicked run minus the calm one is the linear response to a
    # generalised force 0.05 N·m on the hinge for 10 ms, ∫e^{As}ds·b_f with b_f = M⁻¹·e_hinge
    # (the belt drive's −536 /s damping included). Second-order terms of a 1e-4 rad deflection
    # and RK4 at 1 ms leave well under 1 % between the two.
    model = CART.build_model()
    law = OpenLoop(dt=CART.control_period, signals=CART.signals)
    x0 = CART.from_report([0.0, 0.0, np.pi, 0.0])  # hanging: a stable point to kick
    kick = Disturbance(joint="hinge", time=0.1, value=0.05, duration=0.01)
    kicked = simulate(model, law, x0, duration=0.2, disturbances=[kick])
    calm = simulate(model, law, x0, duration=0.2)
    i = int(np.searchsorted(kicked["time"], 0.11 - 1e-9))
    measured = kicked.states[i] - calm.states[i]
    lin = linearize_rig(CART, at="down")
    data = mujoco.MjData(model)
    data.qpos[:] = x0[:2]  # a 2-dof model: qpos is (slider, hinge)
    mujoco.mj_forward(model, data)
    mass = np.zeros((2, 2))
    mujoco.mj_fullM(model, data, mass)
    augmented = np.zeros((5, 5))
    augmented[:4, :4] = lin.A
    augmented[:4, 4] = np.concatenate([[0.0, 0.0], np.linalg.solve(mass, [0.0, 1.0])])
    predicted = expm(augmented * kick.duration)[:4, 4] * kick.value
    np.testing.assert_allclose(measured[2:], predicted[2:], rtol=0.01)
    np.testing.assert_array_equal(kicked.states[: i - 10], calm.states[: i - 10])


def test_same_seed_same_trajectory_bit_for_bit():
    law = _law("unam_double_pendulum", "pole_placement_digital")
    noisy = Sensing(noise_std=0.001, delay_samples=1)
    runs = [
        simulate(UNAM.build_model(), law, _unam_start(-2.0), duration=0.5, sensing=noisy, seed=s)
        for s in (4, 4, 5)
    ]
    np.testing.assert_array_equal(runs[0].data, runs[1].data)
    assert not np.array_equal(runs[0].data, runs[2].data)


def test_trajectory_columns_follow_the_laws_signals():
    law = _law("unam_double_pendulum", "pole_placement_digital")
    run = simulate(UNAM.build_model(), law, _unam_start(0.0), duration=0.01)
    assert run.columns == (
        "time",
        "shoulder",
        "elbow",
        "shoulder_dot",
        "elbow_dot",
        "shoulder_encoder",
        "elbow_encoder",
        "shoulder_hat",
        "elbow_hat",
        "shoulder_dot_hat",
        "elbow_dot_hat",
        "r",
        "u_cmd",
        "u",
    )
    pid = _law("cartpole", "pid")  # estimates nothing: no _hat columns
    run = simulate(CART.build_model(), pid, [0.0] * 4, duration=0.002)
    assert not [c for c in run.columns if c.endswith("_hat")]


def test_runner_refuses_what_it_cannot_run():
    model = UNAM.build_model()
    law = _law("unam_double_pendulum", "pole_placement_digital")
    with pytest.raises(InputError, match=r"duration must be a positive number of seconds"):
        simulate(model, law, _unam_start(0.0), duration=-1.0)
    with pytest.raises(InputError, match=r"delay_samples must be a whole number >= 0"):
        Sensing(delay_samples=-1)
    with pytest.raises(InputError, match=r"noise_std must be >= 0"):
        Sensing(noise_std=-0.1)
    with pytest.raises(KeyError, match=r"no column 'theta'"):
        simulate(model, law, _unam_start(0.0), duration=0.01)["theta"]
    with pytest.raises(InputError, match=r"disturbances name unknown joints \['wrist'\]"):
        simulate(
            model, law, _unam_start(0.0), duration=0.1, disturbances=[Disturbance("wrist", 0, 1)]
        )
    cart_law = _law("cartpole", "lqr")  # reads the cart-pole's sensors
    with pytest.raises(InputError, match=r"the law reads \('slider_encoder', 'hinge_encoder'\)"):
        simulate(model, cart_law, _unam_start(0.0), duration=0.1)
    slow = OpenLoop(dt=0.0015, signals=Signals(UNAM.sensors, ("motor",)))
    with pytest.raises(InputError, match=r"the law's dt = 0.0015 s is not a whole number"):
        simulate(model, slow, _unam_start(0.0), duration=0.1)

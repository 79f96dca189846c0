"""controllers/ against closed forms, and its failure paths pinned by message."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.linalg

from controllers import (
    PID,
    ControllabilityError,
    DimensionError,
    ObservabilityError,
    acker,
    c2d,
    dkalman,
    dlqi,
    dlqr,
    kalman,
    lqr,
    luenberger,
    map_poles,
    place,
    servo_plant,
)
from tests.conftest import assert_poles_match

# Riccati solvers and eigenvalue routines are backward stable: agreement to ~1e-10 relative
# on these well-conditioned small problems.
RTOL = 1e-10


def test_scalar_continuous_riccati():
    # ẋ = a·x + b·u, cost q·x² + r·u²: s = r·(a + √(a² + b²q/r))/b², k = b·s/r
    a, b, q, r = 1.5, 2.0, 3.0, 0.5
    s = r * (a + np.sqrt(a**2 + b**2 * q / r)) / b**2
    gain = lqr([[a]], [[b]], [[q]], [[r]])
    np.testing.assert_allclose(gain.S, [[s]], rtol=RTOL)
    np.testing.assert_allclose(gain.K, [[b * s / r]], rtol=RTOL)
    np.testing.assert_allclose(gain.poles, [a - b * b * s / r], rtol=RTOL)


def test_scalar_discrete_riccati():
    # s = q + a²·s − (a·b·s)²/(r + b²·s): the positive root of b²s² + (r − a²r − q b²)s − q r = 0
    a, b, q, r = 1.2, 0.5, 2.0, 0.3
    s = np.roots([b**2, r - a**2 * r - q * b**2, -q * r]).real.max()
    gain = dlqr([[a]], [[b]], [[q]], [[r]], dt=0.01)
    np.testing.assert_allclose(gain.S, [[s]], rtol=RTOL)
    np.testing.assert_allclose(gain.K, [[a * b * s / (r + b * b * s)]], rtol=RTOL)
    assert gain.dt == 0.01


def test_lqr_cross_term_equals_completed_square():
    # With N, the cost equals one without N for u' = u + R⁻¹Nᵀx and Q' = Q − N R⁻¹ Nᵀ.
    a = np.array([[0.0, 1.0], [2.0, -0.5]])
    b = np.array([[0.0], [1.0]])
    q, r, n = np.diag([4.0, 1.0]), np.array([[0.5]]), np.array([[0.3], [0.1]])
    with_n = lqr(a, b, q, r, n)
    a2 = a - b @ np.linalg.solve(r, n.T)
    q2 = q - n @ np.linalg.solve(r, n.T)
    without = lqr(a2, b, q2, r)
    np.testing.assert_allclose(with_n.K, without.K + np.linalg.solve(r, n.T), rtol=1e-9)


def test_ackermann_on_companion_form():
    # For the controllable canonical form, K is the difference of characteristic coefficients.
    coeffs = np.array([3.0, -2.0, 5.0])  # s³ + 3s² − 2s + 5
    a = np.zeros((3, 3))
    a[0, 1] = a[1, 2] = 1.0
    a[2, :] = -coeffs[::-1]
    b = np.array([[0.0], [0.0], [1.0]])
    poles = [-1.0, -2.0 + 1.0j, -2.0 - 1.0j]
    desired = np.poly(poles).real[1:]  # s³ + 5s² + 9s + 5
    gain = acker(a, b, poles)
    np.testing.assert_allclose(gain.K, [(desired - coeffs)[::-1]], rtol=RTOL)
    assert_poles_match(gain.poles, poles, 1e-9)


def test_multi_input_placement_and_observer():
    rng = np.random.default_rng(0)
    a = rng.normal(size=(4, 4))
    b = rng.normal(size=(4, 2))
    c = rng.normal(size=(2, 4))
    poles = [-1.0, -2.0, -3.0, -4.0]
    assert_poles_match(place(a, b, poles).poles, poles, 1e-8)
    l_gain = luenberger(a, c, [-5.0, -6.0, -7.0, -8.0])
    assert_poles_match(np.linalg.eigvals(a - l_gain @ c), [-5.0, -6.0, -7.0, -8.0], 1e-8)


def test_servo_plant_is_matlab_lqi_discrete():
    a, b, c = np.array([[1.0]]), np.array([[0.1]]), np.array([[2.0]])
    a_aug, b_aug = servo_plant(a, b, c, dt=0.01)
    np.testing.assert_array_equal(a_aug, [[1.0, 0.0], [-0.02, 1.0]])
    np.testing.assert_array_equal(b_aug, [[0.1], [0.0]])
    gain = dlqi(a, b, c, np.diag([1.0, 10.0]), [[1.0]], dt=0.01)
    assert gain.K.shape == (1, 2)
    assert np.all(np.abs(gain.poles) < 1)


def test_scalar_kalman_closed_forms():
    # continuous: p = (a + √(a² + c²·g²q/r))·r/c², L = p·c/r
    a, g, c, q, r = 0.5, 1.0, 2.0, 3.0, 0.4
    p = (a + np.sqrt(a**2 + c**2 * g**2 * q / r)) * r / c**2
    gains = kalman([[a]], [[g]], [[c]], [[q]], [[r]])
    np.testing.assert_allclose(gains.P, [[p]], rtol=RTOL)
    np.testing.assert_allclose(gains.L_predictor, [[p * c / r]], rtol=RTOL)


def _predictor_covariance(a, c, gq, rn, gain):
    # Steady-state error covariance of x̂⁺ = A·x̂ + B·u + L·(y − C·x̂) for any stable gain L:
    # e⁺ = (A − L·C)·e + G·w − L·v, so P = (A − LC)·P·(A − LC)ᵀ + G·Q·Gᵀ + L·R·Lᵀ.
    closed = a - gain @ c
    return scipy.linalg.solve_discrete_lyapunov(closed, gq + gain @ rn @ gain.T)


def test_discrete_kalman_gains_are_the_minimum_variance_ones():
    # Independent of how dkalman computes its gains: the predictor gain must give the error
    # covariance dkalman reports, and every other gain a larger one; the filter gain must
    # minimise the a-posteriori covariance (I − K·C)·P·(I − K·C)ᵀ + K·R·Kᵀ.
    a = np.array([[1.0, 0.01], [0.05, 1.0]])
    g = np.array([[0.0], [0.01]])
    c = np.array([[1.0, 0.0]])
    qn, rn = np.array([[10.0]]), np.array([[1.0]])
    gains = dkalman(a, g, c, qn, rn, dt=0.01)
    gq = g @ qn @ g.T
    p_opt = _predictor_covariance(a, c, gq, rn, gains.L_predictor)
    np.testing.assert_allclose(p_opt, gains.P, rtol=1e-8)  # Lyapunov vs Riccati solvers
    l_dlqe, _, _ = control.dlqe(a, g, c, qn, rn)  # python-control's predictor gain
    np.testing.assert_allclose(gains.L_predictor, l_dlqe, rtol=1e-8)

    def posterior(k):
        i_kc = np.eye(2) - k @ c
        return i_kc @ gains.P @ i_kc.T + k @ rn @ k.T

    m_opt = posterior(gains.L_filter)
    rng = np.random.default_rng(0)
    for _ in range(20):
        delta = 1e-3 * rng.standard_normal(gains.L_predictor.shape)
        perturbed = _predictor_covariance(a, c, gq, rn, gains.L_predictor + delta)
        # optimality: P(L + δ) − P(L) is positive semidefinite (second order in δ)
        assert np.linalg.eigvalsh(perturbed - p_opt).min() > -1e-12 * np.abs(p_opt).max()
        assert np.trace(perturbed) > np.trace(p_opt)
        assert np.trace(posterior(gains.L_filter + delta)) > np.trace(m_opt)


def test_discretisation_and_pole_map():
    a, b = np.array([[-2.0]]), np.array([[1.0]])
    ad, bd, _, _ = c2d(a, b, dt=0.1)
    np.testing.assert_allclose(ad, [[np.exp(-0.2)]], rtol=RTOL)
    np.testing.assert_allclose(bd, [[(1 - np.exp(-0.2)) / 2]], rtol=RTOL)
    at, _, _, _ = c2d(a, b, dt=0.1, method="tustin")
    np.testing.assert_allclose(at, [[(1 - 0.1) / (1 + 0.1)]], rtol=RTOL)
    np.testing.assert_allclose(
        map_poles([-2.0, -1 + 1j], dt=0.1), np.exp(np.array([-0.2, -0.1 + 0.1j])), rtol=RTOL
    )
    with pytest.raises(ValueError, match=r"method must be one of zoh, tustin; got 'euler'"):
        c2d(a, b, dt=0.1, method="euler")


def test_pid_matches_its_transfer_function_and_limits():
    pid = PID(kp=2.0, ki=5.0, kd=0.1, tf=0.01, dt=0.001)
    errors = np.sin(np.arange(200) * 0.05)
    state, outputs = pid.initial_state(), []
    for e in errors:
        state, u = pid.step(state, e)
        outputs.append(u)
    _, expected = control.forced_response(pid.transfer_function(), U=errors)
    np.testing.assert_allclose(outputs, expected, rtol=1e-9, atol=1e-9)
    # anti-windup: held at the limit for a long time, the integrator does not grow unboundedly
    clipped = PID(kp=1.0, ki=10.0, kd=0.0, tf=0.01, dt=0.01, u_max=1.0)
    state = clipped.initial_state()
    for _ in range(1000):
        state, u = clipped.step(state, 5.0)
    assert u == 1.0
    assert state[0] < 1.0  # without anti-windup it would be 50


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (
            lambda: lqr(np.eye(2), [[1.0], [1.0]], np.eye(2), [[1.0]]),
            ControllabilityError,
            r"\(A, B\) is not controllable: Kalman rank 1 of 2",
        ),
        (
            lambda: lqr([[1.0]], [[1.0]], [[-1.0]], [[1.0]]),
            ValueError,
            r"Q must be positive semidefinite",
        ),
        (
            lambda: dlqr([[1.0]], [[1.0]], [[1.0]], [[0.0]], dt=0.1),
            ValueError,
            r"R must be positive definite",
        ),
        (
            lambda: lqr([[1.0]], [[1.0]], np.eye(2), [[1.0]]),
            DimensionError,
            r"Q is 2×2; expected 1×1",
        ),
        (
            lambda: lqr(
                [[1.0, 2.0], [0.0, 1.0]], [[1.0], [1.0]], [[1.0, 1.0], [0.0, 1.0]], [[1.0]]
            ),
            ValueError,
            r"Q must be symmetric",
        ),
        (
            lambda: acker([[0, 1], [0, 0]], [[0], [1]], [-1.0]),
            DimensionError,
            r"need 2 poles for a 2-state system; got 1",
        ),
        (
            lambda: acker([[0, 1], [0, 0]], [[0], [1]], [-1 + 1j, -2.0]),
            ValueError,
            r"conjugate pairs",
        ),
        (
            lambda: place(np.eye(3, k=1), np.eye(3)[:, 1:], [-1.0, -1.0, -1.0]),
            ValueError,
            r"a pole repeats 3 times; with 2 inputs at most 2",
        ),
        (
            lambda: luenberger(np.eye(2), [[1.0, 0.0]], [-1.0, -2.0]),
            ObservabilityError,
            r"\(A, C\) is not observable: Kalman rank 1 of 2",
        ),
        (
            lambda: dlqr([[1.0]], [[1.0]], [[1.0]], [[1.0]], dt=-1.0),
            ValueError,
            r"dt must be None \(continuous\) or a positive number",
        ),
        (lambda: PID(kp=1, ki=1, kd=1, tf=0.0, dt=0.001), ValueError, r"tf must be > 0 s"),
    ],
)
def test_failure_paths(call, error, message):
    with pytest.raises(error, match=message):
        call()


def test_lqg_loop_poles_are_controller_and_estimator_poles():
    # Separation principle: the observer-based loop [x; e] is block triangular.
    from controllers import dlqg

    a = np.array([[1.0, 0.01], [0.05, 1.0]])
    b = np.array([[0.0], [0.01]])
    c = np.array([[1.0, 0.0]])
    gain, est = dlqg(a, b, c, np.eye(2), [[1.0]], [[1.0]], [[0.1]], dt=0.01)
    k, l_pred = gain.K, est.L_predictor
    loop = np.block([[a, -b @ k], [l_pred @ c, a - b @ k - l_pred @ c]])
    expected = np.concatenate([gain.poles, np.linalg.eigvals(a - l_pred @ c)])
    assert_poles_match(np.linalg.eigvals(loop), expected, 1e-9)


def test_ars_climbs_a_quadratic_with_a_known_optimum():
    # return = −|M − M*|²: ARS must approach M* from zero using returns alone.
    from controllers.ars import ARSConfig, RunningStats, ars_iteration

    target = np.array([[1.0, -2.0, 0.5]])

    def rollout(policy):
        return -float(np.sum((policy.M - target) ** 2)), np.zeros((1, 3))

    m, stats = np.zeros((1, 3)), RunningStats.empty(3)
    rng = np.random.default_rng(0)
    start = -float(np.sum(target**2))
    for _ in range(200):
        m, stats, _ = ars_iteration(m, stats, rollout, rng, ARSConfig(step_size=0.05))
    assert -float(np.sum((m - target) ** 2)) > 0.01 * start  # within 1 % of the start's error


def test_running_stats_match_numpy():
    from controllers.ars import RunningStats

    data = np.random.default_rng(1).normal(size=(50, 3)) * [1.0, 10.0, 0.1]
    stats = RunningStats.empty(3).update(data[:20]).update(data[20:])
    np.testing.assert_allclose(stats.mean, data.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(stats.std, data.std(axis=0, ddof=1), rtol=1e-12)
    from controllers.ars import ARSConfig

    with pytest.raises(ValueError, match=r"need 1 <= top_directions <= n_directions"):
        ARSConfig(n_directions=2, top_directions=3)

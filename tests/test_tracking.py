"""controllers.tracking: time-varying LQR and Kalman recursions and the law that follows a
plan with them; the hysteresis switch's hand-over across whole encoder turns. No MuJoCo."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from controllers import dkalman, dlqr, luenberger
from controllers.exceptions import DimensionError
from controllers.laws import Signals
from controllers.observer import ObserverFeedback
from controllers.switch import CatchRegion, HysteresisSwitch
from controllers.tracking import TrajectoryTracker, tv_kalman, tvlqr
from tests.conftest import step_batch_and_each

N, M, P = 4, 1, 2
SIGNALS = Signals(outputs=("y0", "y1"), inputs=("u",), estimates=("x0", "x1", "x2", "x3"))
# Sums of products of O(1) numbers over ≤ 60 steps of a stable recursion: rounding stays a
# few hundred ulps of the cost.
COST_RTOL = 1e-10


def _models(count: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    # a discrete, time-varying, open-loop unstable pair; two position outputs
    rng = np.random.default_rng(seed)
    dt = 0.01
    a = np.repeat((np.eye(N) + dt * np.eye(N, k=2))[None], count, axis=0)
    a[:, 2, 1] = 0.05 + 0.03 * np.sin(np.arange(count) / 5)
    a[:, 3, 0] = 0.02 * rng.standard_normal(count)
    b = np.repeat(np.array([[0.0], [0.0], [dt], [-2 * dt]])[None], count, axis=0)
    b[:, 3, 0] *= 1 + 0.2 * np.cos(np.arange(count) / 7)
    return a, b, np.eye(N)[:P]


def _cost(a, b, q, r, gains, terminal, x0):
    # Σ xᵀQx + uᵀRu over the steps, plus xᵀ·terminal·x at the last model
    x, total = x0, 0.0
    for k in range(len(a) - 1):
        u = -gains[k] @ x
        total += x @ q @ x + u @ r @ u
        x = a[k] @ x + b[k] @ u
    return total + x @ terminal @ x


def test_tvlqr_gains_are_the_optimal_ones_and_their_cost_is_p0():
    a, b, _ = _models(40)
    q, r = np.diag([10.0, 10.0, 0.1, 0.1]), np.array([[0.5]])
    gains, costs = tvlqr(a, b, q, r)
    x0 = np.array([0.1, -0.2, 0.3, 0.05])
    best = _cost(a, b, q, r, gains, costs[-1], x0)
    assert best == pytest.approx(x0 @ costs[0] @ x0, rel=COST_RTOL)
    rng = np.random.default_rng(1)
    for _ in range(5):  # any other gain sequence costs more
        other = gains + 0.05 * rng.standard_normal(gains.shape)
        assert _cost(a, b, q, r, other, costs[-1], x0) > best
    # the last gain is the goal's steady-state LQR
    steady = dlqr(a[-1], b[-1], q, r, dt=0.01).K
    np.testing.assert_allclose(gains[-1], np.atleast_2d(steady), rtol=1e-9)


def test_tv_kalman_converges_to_the_steady_state_filter():
    count = 3000
    a, b, c = _models(1)
    a, b = np.repeat(a, count, axis=0), np.repeat(b, count, axis=0)
    rn = 0.01 * np.eye(P)
    gains = tv_kalman(a, b, c, 2.0, np.zeros((N, N)), rn, np.eye(N))
    steady = dkalman(a[0], b[0], c, [[2.0]], rn, dt=0.01).L_filter
    # the Riccati recursion contracts geometrically; 3000 steps leave rounding only
    np.testing.assert_allclose(gains[-1], steady, rtol=1e-8, atol=1e-12)
    assert np.max(np.abs(gains[0] - steady)) > 1e-3  # it did start elsewhere


def _tracker(count: int = 30, weight: float = 1.0) -> tuple[TrajectoryTracker, np.ndarray]:
    # a nominal trajectory of the linear time-varying plant itself
    a, b, c = _models(count)
    inputs = 0.3 * np.sin(np.arange(count) / 4)[:, None]
    inputs[-1] = 0.0
    states = np.zeros((count, N))
    states[0] = [0.2, -0.1, 0.0, 0.0]
    for k in range(count - 1):
        states[k + 1] = a[k] @ states[k] + b[k] @ inputs[k]
    gains, _ = tvlqr(a, b, weight * np.eye(N), [[1.0]])
    filters = tv_kalman(a, b, c, 1.0, 1e-8 * np.eye(N), 1e-4 * np.eye(P), 1e-2 * np.eye(N))
    law = TrajectoryTracker(
        dt=0.01,
        signals=SIGNALS,
        states=states,
        inputs=inputs,
        A=a,
        B=b,
        C=c,
        gains=gains,
        filters=filters,
    )
    return law, a


def test_the_tracker_on_its_own_plant_replays_the_plan():
    law, a = _tracker()
    state, x = law.initial_state(), law.states[0].copy()
    for k in range(law.samples - 1):
        state, u, estimate = law.step(state, law.C @ x)
        # on the nominal path every error is zero: the input is the plan's, exactly
        assert u == pytest.approx(law.inputs[k], abs=1e-12)
        np.testing.assert_allclose(estimate, law.states[k], atol=1e-12)
        x = a[k] @ x + law.B[k] @ u


def test_the_tracker_pulls_an_offset_start_onto_the_plan():
    law, a = _tracker(300, weight=100.0)
    state, x = law.initial_state(), law.states[0] + np.array([0.02, -0.02, 0.0, 0.0])
    errors = []
    for k in range(law.samples - 1):
        state, u, _ = law.step(state, law.C @ x)
        x = a[k] @ x + law.B[k] @ u
        errors.append(np.max(np.abs(x - law.states[k + 1])))
    assert errors[-1] < 0.2 * errors[0]


def _reference_tracker_step(law: TrajectoryTracker, k: int, error: list, y: list):
    # The tracker's documented sample in plain Python floats, loops and all: ē = e⁻ +
    # L_k·(y − C·(x_k + e⁻)), u = clip(u_k − K_k·ē), e⁻ = A_k·ē + B_k·(u − u_k); past the last
    # sample it holds the goal's model, gain and filter.
    k = min(k, law.samples - 1)
    n, p = len(error), len(y)
    c, x_k = law.C.tolist(), law.states[k].tolist()
    innovation = [y[i] - sum(c[i][j] * (x_k[j] + error[j]) for j in range(n)) for i in range(p)]
    filters, gains = law.filters[k].tolist(), law.gains[k].tolist()
    corrected = [error[j] + sum(filters[j][i] * innovation[i] for i in range(p)) for j in range(n)]
    u_k = float(law.inputs[k][0])
    u = u_k - sum(gains[0][j] * corrected[j] for j in range(n))
    u = min(max(u, -law.u_max), law.u_max)
    a, b = law.A[k].tolist(), law.B[k].tolist()
    predicted = [
        sum(a[i][j] * corrected[j] for j in range(n)) + b[i][0] * (u - u_k) for i in range(n)
    ]
    estimate = [x_k[j] + corrected[j] for j in range(n)]
    return min(k + 1, law.samples - 1), predicted, u, estimate


def test_a_batch_of_trackers_is_its_documented_sample_in_plain_python():
    # Three runs of a plan's tracker past its end (holding the goal), the input limit cutting
    # in: each member's input and estimate are the plain-Python reference's, to the rounding
    # of sums of a few O(1) products in another order (1e-12).
    law, a = _tracker()
    law = dataclasses.replace(law, u_max=0.8 * float(np.max(np.abs(law.inputs))))
    starts = law.states[0] + np.array([[0.0] * N, [0.01, 0, 0, 0], [0, -0.02, 0.01, 0]])
    batch_state, xs = law.initial_state(3), starts.copy()
    singles = [law.initial_state() for _ in range(3)]
    reference = [(0, [0.0] * N) for _ in range(3)]
    clipped = 0
    for k in range(law.samples + 5):
        y = xs @ law.C.T
        batch_state, u_batch, estimates = step_batch_and_each(
            law, batch_state, singles, y, np.zeros(3)
        )
        for i in range(3):
            step, error = reference[i]
            step, error, u, estimate = _reference_tracker_step(law, step, error, y[i].tolist())
            reference[i] = (step, error)
            assert u_batch[i, 0] == pytest.approx(u, rel=1e-12, abs=1e-12)
            np.testing.assert_allclose(estimates[i], estimate, rtol=1e-12, atol=1e-12)
            clipped += abs(u) == law.u_max
        xs = xs @ a[min(k, law.samples - 1)].T + u_batch @ law.B[min(k, law.samples - 1)].T
    assert clipped > 0  # the limit did cut in


def test_a_run_handed_back_is_held_at_the_goal_not_started_again():
    law, _ = _tracker()
    estimate = law.states[-1] + 0.01
    state = law.seeded_state(estimate)
    assert state[0] == law.samples - 1
    np.testing.assert_allclose(law.prediction(state), estimate, rtol=1e-15)


def test_tracker_shapes_are_checked_by_name():
    law, _ = _tracker()
    with pytest.raises(DimensionError, match=r"gains is \(29, 1, 4\); expected \(30, 1, 4\)"):
        TrajectoryTracker(**{**_fields(law), "gains": law.gains[:-1]})


def _fields(law) -> dict:
    names = ("dt", "signals", "states", "inputs", "A", "B", "C", "gains", "filters")
    return {n: getattr(law, n) for n in names}


def _observer_law(centre: float) -> ObserverFeedback:
    a, b, c = _models(1)
    a, b = a[0], b[0]
    k = dlqr(a, b, np.eye(N), [[1.0]], dt=0.01).K
    return ObserverFeedback(
        A=a,
        B=b,
        C=c,
        K=k,
        L=luenberger(a, c, [0.5, 0.55, 0.6, 0.65]),
        dt=0.01,
        x_op=np.array([centre, 0.0, 0.0, 0.0]),
        y_op=np.array([centre, 0.0]),
        u_op=np.zeros(1),
        signals=SIGNALS,
    )


def _switch(catch_after: float = 0.0, states=("x0",)) -> HysteresisSwitch:
    return HysteresisSwitch(
        first=_observer_law(0.0),
        second=_observer_law(0.0),
        region=CatchRegion(
            outputs=("y0",),
            center=(0.0,),
            catch=(0.1,),
            release=(0.5,),
            wrap=(True,),
            states=states,
        ),
        catch_after=catch_after,
    )


def test_a_catch_after_whole_turns_moves_the_estimate_by_those_turns():
    # The first law has counted a whole turn: it estimates and reads x0 = 2π + 0.01. The
    # second law is caught wrapped, so it must start from 0.01, and the switch's estimate
    # stays in the encoders' frame.
    switch = _switch()
    turned = np.array([2 * math.pi + 0.01, 0.0, 0.0, 0.0])
    state = switch.seeded_state(turned)
    state, _, estimate = switch.step(state, np.array([turned[0], 0.0]))
    assert int(state.mode) == 1
    assert switch.second.prediction(state.second)[0] == pytest.approx(0.01, abs=0.01)
    assert estimate[0] == pytest.approx(2 * math.pi + 0.01, abs=0.01)


def test_without_named_states_the_turns_reach_the_second_law():
    # what the shift is for: the same hand-over without it seeds the second law a turn off
    switch = _switch(states=())
    turned = np.array([2 * math.pi + 0.01, 0.0, 0.0, 0.0])
    state = switch.step(switch.seeded_state(turned), np.array([turned[0], 0.0])).state
    # (the observer has already pulled it part of the way towards the wrapped reading)
    assert switch.second.prediction(state.second)[0] > 0.5


def test_no_catch_before_catch_after():
    switch = _switch(catch_after=0.05)  # five samples at 10 ms
    state = switch.initial_state()
    modes = []
    for _ in range(8):
        state = switch.step(state, np.zeros(2)).state
        modes.append(int(state.mode))
    assert modes == [0, 0, 0, 0, 0, 1, 1, 1]


def test_bad_switch_timing_and_region_states_are_named():
    with pytest.raises(ValueError, match=r"catch_after must be a finite number of seconds ≥ 0"):
        _switch(catch_after=-1.0)
    with pytest.raises(ValueError, match=r"region states \['z'\] are not estimated"):
        _switch(states=("z",))
    with pytest.raises(DimensionError, match=r"states needs one entry per output"):
        CatchRegion(
            outputs=("y0",),
            center=(0.0,),
            catch=(0.1,),
            release=(0.5,),
            wrap=(True,),
            states=("x0", "x1"),
        )

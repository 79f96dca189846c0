"""The sampling swing-up (MPPI, :mod:`controllers.sampling` on :mod:`pendsim.sampling`): its
rollouts are the twin's steps, it swings up from hanging and from a thrown state and is caught,
every input within the limit, a batch is each run alone, its latency is one MPC step, and bad
settings are refused in one line."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from controllers.exceptions import DimensionError
from controllers.exceptions import InputError as LawInputError
from controllers.sampling import SampledSwingup
from pendsim import rigs
from pendsim.designs import runnable_law
from pendsim.errors import InputError
from pendsim.rigs.dfki_pendubot.designs import CATCH_ANGLE
from pendsim.sampling import energy_gap, links, sampled_swingup, sampled_switch
from pendsim.simulate import simulate
from pendsim.studies import realaigym

RIG = "dfki_pendubot"


def _law() -> SampledSwingup:
    return runnable_law(rigs.get(RIG), "mppi").first


def _fields(law) -> dict:
    return {f.name: getattr(law, f.name) for f in dataclasses.fields(law)}


def _wrapped(gap: np.ndarray) -> np.ndarray:
    return np.abs((gap + np.pi) % (2 * np.pi) - np.pi)


def test_the_rollouts_are_the_twins_steps_one_after_another():
    # Each rollout is advance() applied step by step with its input held: the same casadi
    # arithmetic, one call mapped over the sequences against one call per step, so they agree
    # to round-off (1e-12 of states of order 10).
    law = _law()
    rng = np.random.default_rng(0)
    start = np.array([2.0, 1.0, -3.0, 6.0])
    inputs = np.clip(rng.normal(0, 3, (law.samples, law.horizon)), -law.u_max, law.u_max)
    states = law.rollouts(start, inputs)
    assert states.shape == (law.samples, law.horizon + 1, 4)
    for k in (0, 1, law.samples - 1):
        x = start
        assert np.array_equal(states[k, 0], start)
        for j in range(law.horizon):
            x = law.advance(x, float(inputs[k, j]))
            np.testing.assert_allclose(states[k, j + 1], x, rtol=0, atol=1e-12)


def test_the_links_are_each_hinge_and_the_hinges_before_it():
    # absolute link angles on a serial chain: the pendubot's link 2 is q1 + q2; a cart's
    # slider is no link
    np.testing.assert_array_equal(links(rigs.get(RIG)), [[1, 0, 0, 0], [1, 1, 0, 0]])
    np.testing.assert_array_equal(links(rigs.get("cartpole")), [[0, 1, 0, 0]])


@pytest.mark.parametrize(
    ("start", "why"),
    [
        ((0.0, 0.0, 0.0, 0.0), "hanging at rest"),
        ((np.pi - 1.2, 2.0, 6.0, -10.0), "thrown over: link 1 past the top, the elbow spinning"),
    ],
)
def test_it_swings_up_from_any_state_and_is_caught_within_the_limit(start, why):
    # From hanging the pendubot is up (its tip above the leaderboard's 0.45 m, to stay) in
    # 0.7 s on the global test; 2 s leaves room for a slower start and the catch. The end is
    # judged by the leaderboard's success box.
    rig = rigs.get(RIG)
    model = rig.build_model()
    law = runnable_law(rig, "mppi")
    run = simulate(model, law, np.array(start), duration=3.0)
    states = np.column_stack([run[s] for s in ("shoulder", "elbow", "shoulder_dot", "elbow_dot")])
    heights = realaigym.tip_height(rig, model, states)
    up = heights > realaigym.height_threshold(rig, model, "upright")
    up_from = np.flatnonzero(~up)[-1] + 1
    assert run["time"][up_from] < 2.0, why
    gap = states[-1] - rig.equilibrium_state("upright")
    gap[:2] = _wrapped(gap[:2])
    assert np.all(np.abs(gap) <= realaigym.tolerance(rig)), why
    assert np.all(np.abs(run["u"]) <= rig.Params().u_max)


def test_near_the_top_the_balance_lqrs_closed_loop_is_tried():
    # The guide: the discrete LQR of the balance weights designed for one 10 ms MPC step on the
    # twin, run in closed loop along it. At the top it asks for nothing (the twin's drift
    # there is sin(π)'s round-off, 1e-16 of gravity's torque: 1e-12); a state whole turns away
    # gets the same inputs (round-off of angles ~10: 1e-9); a small tilt is brought back
    # inside the catch box all along, and three horizons on (each from where the last ended)
    # it has all but gone: the closed loop's slowest pole, 0.954 a step, leaves 0.954¹⁵⁰ ≈
    # 1e-3 of it (its transient peaks at about 7 times the tilt: 0.05 of it is a bound with
    # room).
    law = _law()
    assert law.guide is not None
    top = np.asarray(law.goal, dtype=float)
    np.testing.assert_allclose(law.guide(top), 0.0, rtol=0, atol=1e-12)
    tilt = top + np.array([0.03, -0.05, 0.0, 0.0])
    inputs = law.guide(tilt)
    assert inputs.shape == (law.horizon,)
    assert np.all(np.abs(inputs) <= law.u_max)
    turned = tilt + np.array([2 * np.pi, -4 * np.pi, 0.0, 0.0])
    np.testing.assert_allclose(law.guide(turned), inputs, rtol=0, atol=1e-9)
    x = tilt
    for _ in range(3):
        for u in law.guide(x):
            x = law.advance(x, float(u))
            assert np.all(_wrapped(x[:2] - top[:2]) < CATCH_ANGLE)
    assert np.linalg.norm(x - top) < 0.05 * np.linalg.norm(tilt - top)
    assert law.nearby(tilt)
    assert not law.nearby(top + np.array([np.pi, 0.0, 0.0, 0.0]))


def test_a_batch_steps_each_run_as_it_would_alone():
    # each run draws its own random numbers, from (seed, MPC steps solved): bit for bit
    law = _law()
    rng = np.random.default_rng(3)
    starts = np.array([0.0, 0.0, 0.0, 0.0]) + rng.normal(0, 0.5, (3, 4))
    batch = law.initial_state(3)
    alone = [law.initial_state() for _ in starts]
    x = starts.copy()
    for _ in range(12):
        y = x @ law.C.T
        together = law.step(batch, y)
        for i in range(3):
            one = law.step(alone[i], y[i])
            assert np.array_equal(one.u, together.u[i])
            assert np.array_equal(one.state.sequence, together.state.sequence[i])
            alone[i] = one.state
        batch = together.state
        x = law.predict(x, together.u[:, 0])


def test_a_solve_takes_effect_one_mpc_step_later():
    # The latency is one MPC step: the first step of a fresh law holds nothing solved (0),
    # and each later step holds the first input of the solve made at the step before.
    law = _law()
    state = law.initial_state()
    x = np.array([0.5, -0.3, 1.0, 2.0])
    solved = []
    for sample in range(3 * law.every):
        out = law.step(state, law.C @ x)
        if sample % law.every == 0:
            expected = 0.0 if not solved else solved[-1][0]
            assert float(out.u[0]) == pytest.approx(expected, abs=0)
            solved.append(np.array(out.state.sequence))
        state = out.state
        x = law.predict(x[None], np.asarray(out.u)[None])[0]
    assert law.latency == pytest.approx(law.every * law.dt)


def test_the_update_is_the_exponentially_weighted_mean_of_the_samples():
    # With the rollouts' cost known, the update is Σ exp(−(S − S_min)/λ)·U / Σ exp(…): here
    # a model that stands still, so each sequence's cost is its effort alone.
    law = _law()
    still = dataclasses.replace(
        law, rollouts=lambda x, u: np.broadcast_to(x, (u.shape[0], u.shape[1] + 1, len(x)))
    )
    start = np.asarray(law.goal, dtype=float)
    sequence = np.full(law.horizon, 0.5)
    updated = still.improve(start, sequence, draw=7)
    rng = np.random.default_rng([still.seed, 7])
    noise = rng.normal(0.0, still.spread, (still.samples, still.horizon))
    colored = round(still.colored * still.samples)
    assert colored > 0  # the design's share of correlated sequences is in the draw
    noise[:colored] = still.correlated(noise[:colored])
    noise[0] = 0.0
    inputs = np.clip(sequence + noise, -still.u_max, still.u_max)
    assert still.nearby(start)  # at the goal: the last sequence is the balance LQR's
    inputs[-1] = still.guide(start)
    h = still.every * still.dt
    costs = h * still.effort * np.sum(inputs**2, axis=1)
    weights = np.exp(-(costs - costs.min()) / still.temperature)
    # the same sums in the same order: equal to round-off (rtol 1e-12)
    np.testing.assert_allclose(updated, weights @ inputs / weights.sum(), rtol=1e-12)


def test_the_correlated_noise_keeps_its_spread_and_correlates_over_its_time():
    # First-order noise a·n_(j−1) + √(1 − a²)·e_j from n_0 = e_0 keeps σ at every step and
    # correlates neighbours by a = exp(−h/τ). Over 20000 sequences the standard error of a
    # step's σ is σ/√(2·20000) (0.5 %) and of a correlation 1/√20000 (0.007): 3 % and 0.03
    # are over four of each.
    law = _law()
    white = np.random.default_rng(5).normal(0.0, law.spread, (20000, law.horizon))
    noise = law.correlated(white)
    np.testing.assert_array_equal(noise[:, 0], white[:, 0])
    np.testing.assert_allclose(np.std(noise, axis=0), law.spread, rtol=0.03)
    a = np.exp(-law.every * law.dt / law.correlation)
    for j in (1, law.horizon // 2, law.horizon - 1):
        assert np.corrcoef(noise[:, j - 1], noise[:, j])[0, 1] == pytest.approx(a, abs=0.03)
    assert np.corrcoef(white[:, 0], white[:, 1])[0, 1] == pytest.approx(0.0, abs=0.03)


def test_the_cost_prices_the_time_the_tip_is_not_up_and_the_rates_everywhere():
    # A run held at one state costs (H·h + terminal)·c(x) (no input, no effort): c is
    # angle·d + miss·[d > up] + spin·|rates|² far from the goal, d the tip's drop over the
    # mean link. Links 0.2 m and 0.3 m: the arm tilted by φ at the shoulder, the elbow
    # straight, drops the tip 0.5·(1 − cos φ), d = 2·(1 − cos φ). Exact sums of a few terms:
    # rtol 1e-12.
    law = _law()
    h = law.every * law.dt
    span = law.horizon * h + law.terminal
    goal = np.asarray(law.goal, dtype=float)

    def held(x):
        states = np.broadcast_to(x, (1, law.horizon + 1, len(x)))
        return float(law.cost(states, np.zeros((1, law.horizon)))[0])

    for d in (0.5 * law.up, 2.0 * law.up):  # either side of the tip counting as up
        x = goal + np.array([np.arccos(1 - d / 2), 0.0, 0.0, 0.0])
        expected = span * (law.angle * d + law.miss * (d > law.up))
        assert held(x) == pytest.approx(expected, rel=1e-12)
    # hanging, the rates not weighed as near the goal
    far = goal + np.array([np.pi, 0.0, 5.0, -3.0])
    expected = span * (law.angle * 4.0 + law.miss + law.spin * (25.0 + 9.0))
    assert held(far) == pytest.approx(expected, rel=1e-12)


def test_the_energy_gap_is_the_twins_energy_from_rest_to_the_goal():
    # 0 at the goal, −1 hanging at rest (exact: rtol 1e-12), and constant along a swing with
    # no torque (the pendubot's friction is zero): the rollouts' Runge–Kutta steps of 10 ms
    # on a swing of a few rad/s lose ~(ω·h)⁵ of the energy per step, ~1e-8 of the 7.6 J a
    # swing-up adds over the 50 steps (measured 3e-9); 1e-6 still catches a model whose energy
    # is not the twin's.
    rig = rigs.get(RIG)
    gap = energy_gap(rig, "upright")
    assert float(gap(rig.equilibrium_state("upright"))) == pytest.approx(0.0, abs=1e-12)
    assert float(gap(rig.equilibrium_state("hanging"))) == pytest.approx(-1.0, rel=1e-12)
    law = _law()
    states = law.rollouts(np.array([0.3, 1.0, 2.0, -3.0]), np.zeros((law.samples, law.horizon)))
    along = gap(states[0])
    assert along.shape == (law.horizon + 1,)
    assert np.ptp(along) < 1e-6
    with pytest.raises(InputError, match=r"^goal 'hanging' is the rig's lowest equilibrium"):
        energy_gap(rig, "hanging")


def test_the_cost_prices_the_terminal_energy_above_the_goals_only():
    # At the top with the shoulder turning at ω and the elbow at −ω, link 2 does not turn and
    # its centre moves at l1·ω: the energy above the goal's is (I1 + m2·l1²)·ω²/2, over the
    # 2·g·(m1·r1 + m2·l1 + m2·r2) a swing-up adds. Held there, the run costs its stages plus
    # terminal·energy·that (the rates near the goal priced as before); hanging with the same
    # speeds has less energy than the goal and pays nothing for it. Closed forms: rtol 1e-12.
    law = _law()
    assert law.energy > 0
    p = rigs.get(RIG).Params()
    h = law.every * law.dt
    span = law.horizon * h + law.terminal
    omega = 3.0
    top = np.asarray(law.goal, dtype=float) + np.array([0.0, 0.0, omega, -omega])
    rates = 2 * omega**2
    added = 2 * p.g * (p.m1 * p.r1 + p.m2 * (p.l1 + p.r2))  # J: from hanging to the top
    excess = (p.I1 + p.m2 * p.l1**2) * omega**2 / 2 / added
    states = np.broadcast_to(top, (1, law.horizon + 1, 4))
    cost = float(law.cost(states, np.zeros((1, law.horizon)))[0])
    expected = span * (law.spin + law.rate) * rates + law.terminal * law.energy * excess
    assert cost == pytest.approx(expected, rel=1e-12)
    without = dataclasses.replace(law, energy=0.0)
    assert float(without.cost(states, np.zeros((1, law.horizon)))[0]) == pytest.approx(
        span * (law.spin + law.rate) * rates, rel=1e-12
    )


def test_bad_settings_are_refused_in_one_line():
    rig = rigs.get(RIG)
    common = {"goal": "upright", "samples": 16, "spread": 1.0, "temperature": 1.0}
    with pytest.raises(InputError, match=r"^horizon must be a whole number \(≥ 1\) of 0\.01 s"):
        sampled_swingup(rig, step=0.01, horizon=0.005, **common)  # shorter than one step
    with pytest.raises(InputError, match=r"^step must be a whole number of 0\.002 s"):
        sampled_swingup(rig, step=0.003, horizon=0.3, **common)
    law = _law()
    shape = rf"\({law.samples}, {law.horizon}\)"
    with pytest.raises(InputError, match=rf"^rollouts take {shape} inputs; got \(4, 50\)"):
        law.rollouts(np.zeros(4), np.zeros((4, 50)))
    for name, value, message in (
        ("samples", 1, r"^samples must be a whole number >= 2; got 1"),
        ("spread", 0.0, r"^spread must be finite and > 0; got 0\.0"),
        ("temperature", float("nan"), r"^temperature must be finite and > 0; got nan"),
        ("rate", -1.0, r"^rate must be finite and >= 0; got -1\.0"),
        ("colored", 1.5, r"^colored must be a share in \[0, 1\]; got 1\.5"),
        ("correlation", 0.0, r"^correlation must be finite and > 0; got 0\.0"),
        ("energy_gap", None, r"^energy=\S+ prices the model's energy: give energy_gap; got None"),
        ("link_weights", (1.0,), r"^link_weights needs 2 finite weights > 0 \(or none\)"),
        ("C", np.eye(4)[:2], r"^C needs shape \(4, 4\) \(outputs, states\); got \(2, 4\)"),
    ):
        error = DimensionError if name == "C" else LawInputError
        with pytest.raises(error, match=message):
            type(law)(**{**_fields(law), name: value})
    # a guided design needs an LQR to be guided by (checked before anything is built)
    cart = rigs.get("cartpole")
    mppi = next(d for d in rig.designs if d.name == "mppi")
    guided = dataclasses.replace(mppi, balance="pole_placement", goal="up", start="down")
    with pytest.raises(
        InputError, match=r"^cartpole: design 'mppi' is guided by its balance design's LQR; "
    ):
        sampled_switch(cart, guided, None, params=cart.Params())
    with pytest.raises(LawInputError, match=r"^the readings must determine the state"):
        type(law)(**{**_fields(law), "C": np.diag([1.0, 1.0, 1.0, 0.0])})

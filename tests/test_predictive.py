"""The re-planning swing-up (design ``nmpc``): its MPC against the balance Riccati solution,
its constraints, its warm start, its supervisor, batch = alone, and its bad input."""

from __future__ import annotations

import dataclasses
import types

import numpy as np
import pytest

from controllers.angles import nearest_sample
from controllers.exceptions import InputError as LawInputError
from controllers.predictive import RECOVER, SWING, PredictiveSwingup
from controllers.supervisor import decide, rejoin_at
from pendsim import rigs
from pendsim.declarations import Disturbance
from pendsim.designs import runnable_law
from pendsim.errors import InputError
from pendsim.planning import read_plan
from pendsim.predictive import predictive_swingup
from pendsim.simulate import simulate

PLANS = {
    "cartpole": "down-up",
    "double_cartpole": "down-up",
    "unam_double_pendulum": "down_down-up_up",
    "dfki_pendubot": "hanging-upright",
}


def _one_period_law(name: str, horizon_periods: int = 40) -> PredictiveSwingup:
    # MPC steps of one control period: the problem the balance design's Riccati equation
    # solves, over a finite horizon ended by its solution
    rig = rigs.get(name)
    dt = rig.control_period
    route = read_plan(rig, PLANS[name])
    return predictive_swingup(rig, route, horizon=horizon_periods * dt, step=dt)


@pytest.mark.parametrize("name", list(PLANS))
def test_the_first_move_at_the_goal_is_the_riccati_solutions_lqr(name):
    # A finite horizon ended by the infinite-horizon cost-to-go P is the infinite-horizon
    # problem, so on the linear model the first move is −K·δ exactly. What is left: the twin's
    # linearisation against MuJoCo's (the regression tests hold them to ~1e-6 relative) and
    # the nonlinearity over a deviation δ of 1e-3 (second order: ~1e-3 relative).
    law = _one_period_law(name)
    goal = law.states[-1]
    deviation = np.zeros(len(goal))
    deviation[list(law.pendulum)[-1]] = 1e-3
    reference = np.repeat(goal[None], law.horizon + 1, 0)
    u, _ = law.solve(
        goal + deviation, reference, np.zeros(law.horizon), law.costs[-1], np.zeros(law.horizon)
    )
    lqr = -(law.gains[-1] @ deviation)[0]
    assert abs(lqr) > 1e-3 * law.u_max  # a move worth comparing
    assert u[0] == pytest.approx(lqr, rel=3e-3)


def test_a_solve_warm_started_from_its_optimum_returns_it_in_one_iteration():
    # Gauss–Newton from a point where the gradient vanishes takes a zero step: converge by
    # many iterations, then one more from the result (its inputs and states) moves nothing
    # beyond the QP's accuracy.
    law = runnable_law(rigs.get("unam_double_pendulum"), "nmpc").first
    k = 100
    at = np.minimum(k + law.every * np.arange(law.horizon + 1), law.samples - 1)
    reference, inputs = law.states[at], law.inputs[at[:-1]]
    start = law.states[k] + np.array([0.02, -0.03, 0.1, 0.0])
    terminal = law.costs[at[-1]]
    optimum, states = law.solve(start, reference, inputs, terminal, inputs, iterations=30)
    again, _ = law.solve(start, reference, inputs, terminal, optimum, along=states, iterations=1)
    assert np.max(np.abs(again - optimum)) <= 1e-6 * law.u_max
    # and the converged solve is not the guess: the test has something to hold
    assert np.max(np.abs(optimum - inputs)) > 1e-2


def _recorded(law, of):
    # the law, keeping ``of(step)`` of every sample it steps (what it asked for, before the
    # runner applies it)
    kept = []

    class Recording:
        def __getattr__(self, name):
            return getattr(law, name)

        def step(self, state, y, r=0.0):
            out = law.step(state, y, r)
            kept.append(of(out))
            return out

    return Recording(), kept


def test_every_sample_keeps_the_input_limit_and_the_rail():
    # The cart-pole's rail is its tightest limit: ±0.16 m, the plan rides to 0.14 m. The MPC
    # holds the cart inside the rail less RAIL_MARGIN at its steps; between them the inner
    # LQR may not add more than the end-stop margin (the run would stop there).
    rig = rigs.get("cartpole")
    law, asked = _recorded(runnable_law(rig, "nmpc"), lambda out: np.array(out.u, dtype=float))
    params = rig.Params()
    run = simulate(rig.build_model(), law, rig.equilibrium_state("down"), duration=5.0)
    u = np.concatenate(asked)
    assert np.all(np.abs(u) <= params.u_max)
    assert np.max(np.abs(run[rig.cart.name])) < rig.rail_half_length(params) - 1e-3
    assert np.abs(run["hinge"][-1]) < 0.05  # and it swung up, nominally


def test_the_supervisor_swings_up_again_after_a_kick_throws_it_over():
    # Balanced upright at 5 s, a 0.1 s kick on the elbow of 0.5 N·m throws the pendulum over
    # (it falls out of the release zone); the law takes the plan up again (where the run
    # rejoins it, or from rest hanging), swings up and the balance design catches it before
    # the run ends.
    rig = rigs.get("unam_double_pendulum")
    law = runnable_law(rig, "nmpc")
    watching, modes = _recorded(
        law,
        lambda out: (int(out.state.mode), int(out.state.first.mode), float(out.state.first.k)),
    )

    kick = Disturbance(joint="elbow", time=5.0, value=0.5, duration=0.1)
    run = simulate(
        rig.build_model(),
        watching,
        rig.equilibrium_state("down_down"),
        duration=16.0,
        disturbances=[kick],
    )
    modes = np.array(modes)
    dt = rig.control_period
    before = modes[: round(5.0 / dt)]
    after = modes[round(5.2 / dt) :]
    assert before[-1, 0] == 1  # caught before the kick
    assert np.any(after[:, 0] == 0)  # thrown over: handed back
    # and the plan taken up again before its end (rejoined, or started again from rest)
    assert np.any((after[:, 1] == SWING) & (after[:, 2] < law.first.samples - 1))
    assert after[-1, 0] == 1  # caught again
    goal = rig.equilibrium_state("up_up")
    for joint in rig.pendulum_joints:
        gap = run[joint.name][-1] - goal[rig.joint_names.index(joint.name)]
        assert abs((gap + np.pi) % (2 * np.pi) - np.pi) < 0.05
    assert np.all(np.abs(run["u"]) <= rig.Params().u_max)


def test_a_run_off_the_plan_rejoins_it_or_its_mirror_image_where_it_is_nearest():
    # The pendubot's twin is odd under x → −x, u → −u and hanging and upright are their own
    # mirror images, so the plan negated is a plan as well. A run taken over at the mirror
    # image of the fast plan's sample 250 (0.5 s in, mid-swing), a whole turn round on the
    # shoulder, has its elbow 1.9 rad from the start's and the goal's: the supervisor takes
    # it straight to that sample of the mirror image, by that turn (an exact match: no other
    # sample is as near), and one sample later it is at the next. A run spinning at 30 rad/s
    # on each joint, more than the rejoin box (REJOIN × the tracking's 1 rad/s) beyond every
    # sample's rates (the plan's fastest is 11 rad/s), is brought to rest instead.
    # (the readings here jump from state to state: the law takes them as they are and as
    # fresh, so the supervisor's decisions are tested, not its filter's)
    law = runnable_law(rigs.get("dfki_pendubot"), "nmpc").law.first
    identity = np.broadcast_to(np.linalg.inv(law.C), law.filters.shape)
    law = dataclasses.replace(law, filters=identity, delay=0)
    assert law.mirrored
    k, turn = 250, np.array([2 * np.pi, 0.0, 0.0, 0.0])
    x = -law.states[k] + turn
    assert np.max(np.abs(x - law.states[0] - turn)[list(law.pendulum)]) > law.lost
    out = law.step(law.seeded_state(x), x @ law.C.T)
    assert int(out.state.mode) == SWING
    assert float(out.state.k) == k + 1
    assert float(out.state.sign) == -1.0
    assert np.allclose(out.state.offset, turn, atol=1e-12)
    # Lost again before coming to rest or to the plan's end, a run that has used up its
    # rejoins (one, here) may not rejoin: at the next MPC step, at the plan's own sample 100
    # (the mirror image's sample 255 is more than `lost` away), it is brought to rest instead
    # of taking that sample up; a law with a rejoin left takes it up.
    once = dataclasses.replace(law, rejoins=1, regain=0.1)
    elsewhere = law.states[100]
    assert np.max(np.abs(elsewhere + law.states[k + law.every] - turn)[1]) > law.lost
    assert law.rejoin_at(elsewhere) is not None  # a sample it would take up
    recovering = None
    for rule, expected in ((law, SWING), (once, RECOVER)):
        state = rule.step(rule.seeded_state(x), x @ law.C.T).state
        for _ in range(law.every - 1):
            state = rule.step(state, x @ law.C.T).state
        state = recovering = rule.step(state, elsewhere @ law.C.T).state
        assert int(state.mode) == expected
    # Recovering, it regains a rejoin per 1/regain MPC steps (ten) spent so and, still lost
    # there, takes that sample up at the MPC step after the tenth: not before.
    modes, state = [], recovering
    for _ in range((round(1 / once.regain) + 1) * law.every):
        state = once.step(state, elsewhere @ law.C.T).state
        modes.append(int(state.mode))
    steps = modes[law.every - 1 :: law.every]  # the decision of each MPC step
    assert steps == [RECOVER] * (len(steps) - 1) + [SWING]
    # with no regain (the default) it goes on recovering there
    never, state = dataclasses.replace(once, regain=0.0), recovering
    for _ in range((round(1 / once.regain) + 1) * law.every):
        state = never.step(state, elsewhere @ law.C.T).state
        assert int(state.mode) == RECOVER
    spinning = law.states[0] + np.array([0.0, 0.0, 30.0, -30.0])
    assert np.all(np.max(np.abs(law.states[:, 2:]), axis=0) < 30.0 - law.rejoin * 1.0)
    out = law.step(law.seeded_state(spinning), spinning @ law.C.T)
    assert int(out.state.mode) == RECOVER


def test_a_rejoin_lands_within_lost_of_the_plan_on_the_watched_angles():
    # A sample more than `lost` from the run on a watched angle would be lost again at the
    # next MPC step, so the rejoin box is capped there at `lost`, whatever the weights'
    # deviations allow (on the pendubot REJOIN / √Q = 1.2 rad on each angle). On a route of
    # one sample (the fast plan's sample 250, mid-swing), a run 1.1 rad ahead of it on the
    # shoulder, its other states on it, is inside the weights' box but is not taken up; 0.9
    # rad ahead, it is.
    law = runnable_law(rigs.get("dfki_pendubot"), "nmpc").law.first
    k = 250
    route = types.SimpleNamespace(
        **{f: getattr(law, f) for f in ("Q", "angles", "pendulum", "lost", "rejoin", "envelope")},
        states=law.states[k : k + 1],
        samples=1,
        mirrored=False,
    )
    scales = 1 / np.sqrt(np.diag(law.Q))
    ahead = np.array([1.1, 0.0, 0.0, 0.0])
    assert law.lost < 1.1 < law.rejoin * scales[0]
    assert nearest_sample(law.states[k] + ahead, route.states, law.angles, scales, law.rejoin)
    assert rejoin_at(route, law.states[k] + ahead) is None
    joined = rejoin_at(route, law.states[k] + 0.9 / 1.1 * ahead)
    assert joined is not None
    assert joined[0] == 0.0
    assert joined[2] == 1.0


def test_a_run_faster_than_the_plans_envelope_is_lost_and_rejoins_nowhere():
    # A run faster on a rate than `envelope` times the plan's own peak of it is not following
    # the plan (on the pendubot such a run, rejoined, pumped the passive elbow up to 100
    # rad/s). At the fast plan's sample where the elbow is at its fastest, a run on that
    # sample but for its elbow rate follows it at 0.99 of the envelope (the angles on it:
    # nowhere near `lost`) and rejoins it there; at 1.01 it is lost and taken up nowhere.
    law = runnable_law(rigs.get("dfki_pendubot"), "nmpc").law.first
    assert 1 < law.envelope < np.inf
    elbow = len(law.states[0]) // 2 + law.pendulum[-1]  # the elbow's rate in the state
    k = int(np.argmax(np.abs(law.states[:, elbow])))
    peak = law.states[k, elbow]
    for share, followed in ((0.99, True), (1.01, False)):
        x = law.states[k].copy()
        x[elbow] = share * law.envelope * peak
        mode, at, *_, rejoined = decide(law, SWING, float(k), np.zeros(4), 1.0, 0, 0.0, x)
        assert (mode == SWING) is followed
        if followed:  # followed from where it was, not lost and rejoined
            assert (at, rejoined) == (float(k), 0.0)
        assert (rejoin_at(law, x) is not None) is followed
    # with no envelope the faster run follows the plan
    free = dataclasses.replace(law, envelope=np.inf)
    assert decide(free, SWING, float(k), np.zeros(4), 1.0, 0, 0.0, x)[0] == SWING


def test_a_batch_steps_each_run_as_it_would_alone():
    # every run's solve is its own; the per-sample parts are elementwise (bit for bit)
    law = runnable_law(rigs.get("dfki_pendubot"), "nmpc").law.first
    rng = np.random.default_rng(3)
    starts = law.states[0] + rng.normal(0, 0.05, (3, len(law.states[0])))
    batch = law.seeded_state(starts)
    alone = [law.seeded_state(x) for x in starts]
    x = starts.copy()
    for _ in range(12):
        y = x @ law.C.T
        together = law.step(batch, y)
        for i in range(3):
            one = law.step(alone[i], y[i])
            assert np.array_equal(one.u, together.u[i])
            assert np.array_equal(one.estimate, together.estimate[i])
            alone[i] = one.state
        batch = together.state
        x = law.predict(x, together.u[:, 0])
    assert set(np.asarray(batch.mode).tolist()) <= {SWING, RECOVER}


def test_the_estimator_predicts_across_the_readings_delay():
    # Readings d samples old of the twin's own run, no noise, the estimate started true: the
    # innovations are zero, so the estimate the law acts on must be the twin's state now at
    # every sample, which holds only if the inputs kept are the ones applied since, in order.
    # The law predicts with the same function on the same numbers: equal to rounding.
    d = 5
    law = dataclasses.replace(runnable_law(rigs.get("dfki_pendubot"), "nmpc").law.first, delay=d)
    start = law.states[0]  # hanging at rest: the twin stays there with no input
    true = [start] * (d + 1)  # the twin's states from d samples before the start
    state = law.seeded_state(start)
    inputs = []
    for k in range(80):
        out = law.step(state, law.C @ true[k])  # the readings of d samples back
        np.testing.assert_allclose(out.estimate, true[k + d], rtol=0, atol=1e-12)
        state = out.state
        inputs.append(float(out.u[0]))
        true.append(law.predict(true[-1][None], out.u)[0])
    assert max(map(abs, inputs)) > 0.1 * law.u_max  # the swing has begun: inputs to keep
    with pytest.raises(LawInputError, match=r"^delay must be a whole number of samples >= 0"):
        dataclasses.replace(law, delay=-1)


def test_bad_horizons_steps_and_plans_are_refused_in_one_line():
    rig = rigs.get("unam_double_pendulum")
    route = read_plan(rig, PLANS["unam_double_pendulum"])
    with pytest.raises(InputError, match=r"horizon must be a whole number \(≥ 1\)"):
        predictive_swingup(rig, route, horizon=0.002, step=0.005)  # shorter than one period
    with pytest.raises(InputError, match=r"step must be a whole number of 0\.005 s"):
        predictive_swingup(rig, route, horizon=0.2, step=0.0075)
    with pytest.raises(InputError, match=r"delay must be a whole number of 0\.005 s control"):
        predictive_swingup(rig, route, horizon=0.2, step=0.005, delay=0.0125)
    law = runnable_law(rig, "nmpc").first
    with pytest.raises(LawInputError, match=r"the plan asks for up to 48, beyond ±24"):
        # a goal the plan cannot reach within the input limit
        type(law)(**{**_fields(law), "inputs": law.inputs * 0 + 48.0})
    with pytest.raises(LawInputError, match="horizon must be a whole number ≥ 1"):
        type(law)(**{**_fields(law), "horizon": 0})
    for regain in (-0.1, float("nan")):
        with pytest.raises(LawInputError, match=r"^regain must be a finite share of a rejoin >= 0"):
            type(law)(**{**_fields(law), "regain": regain})
    for envelope in (0.9, float("nan")):
        with pytest.raises(LawInputError, match=r"^envelope must be a multiple >= 1 of the plan"):
            type(law)(**{**_fields(law), "envelope": envelope})
    cart = rigs.get("double_cartpole")  # its rail ±1 m
    route = read_plan(cart, PLANS["double_cartpole"])
    for margin in (-0.01, 1.0, float("nan")):
        with pytest.raises(InputError, match=r"^rail_margin must be >= 0 m and less than the rail"):
            predictive_swingup(cart, route, horizon=0.1, step=0.01, rail_margin=margin)


def test_an_unknown_reading_age_is_refused_where_it_cannot_be_found():
    # The readings are predicted to the present from themselves alone: a rig that reads its
    # angles only cannot; an age is whole control periods; and a known delay predicted as
    # well would be predicted twice.
    from pendsim.predictive import reading_age
    from pendsim.tracking import tracking_along

    def aged(name: str, longest: float, delay: float = 0.0):
        rig = rigs.get(name)
        route = read_plan(rig, PLANS[name])
        along = tracking_along(rig, route)
        law = predictive_swingup(rig, route, horizon=0.1, step=0.01, along=along, delay=delay)
        return reading_age(rig, law, law, along, longest=longest)

    with pytest.raises(InputError, match=r"^cartpole: an unknown reading age needs readings of"):
        aged("cartpole", 0.04)
    for longest in (0.0, 0.003, float("nan")):
        with pytest.raises(InputError, match=r"^reading_age must be a whole number \(≥ 1\) of"):
            aged("dfki_pendubot", longest)
    with pytest.raises(InputError, match=r"^a reading age found on line replaces a declared"):
        aged("dfki_pendubot", 0.04, delay=0.004)
    assert aged("dfki_pendubot", 0.04).longest == 20


def test_the_mpc_declarations_defaults_are_the_laws_own():
    # A declared nmpc that leaves an option out runs as predictive_swingup would on its own:
    # the declaration (plain data, importing no machinery) repeats the law's defaults.
    import inspect

    from pendsim.declarations import MPCSwingup

    law = inspect.signature(predictive_swingup).parameters
    declared = {f.name: f.default for f in dataclasses.fields(MPCSwingup)}
    for name in ("iterations", "rejoins", "delay", "rail_margin"):
        assert declared[name] == law[name].default, name


def _fields(law) -> dict:
    return {f.name: getattr(law, f.name) for f in dataclasses.fields(law) if f.init}


def test_the_ceiling_plans_each_plant_on_its_own_model_and_tracks_it():
    # Three perturbed UNAM plants: each gets a plan solved on its own parameters (warm from
    # the shipped one), and the tracker designed on that plant follows it to the goal under the
    # study's noise and delay: a swing-up exists on each, so each succeeds. Seed 2's plants
    # are each caught within 2.1 s, five seconds before the study's deadline, so the verdict
    # does not hang on round-off (seed 0's third plant is caught only at a second try, at the
    # deadline, and a change in the last digits of its plan moves it either side).
    from pendsim.studies import plan_study
    from pendsim.studies.ceiling import ceiling

    rig = rigs.get("unam_double_pendulum")
    study = plan_study(rig, "swingup", "perturbed", n=3, seed=2)
    top = ceiling(study, progress=False)
    assert top["runs"] == 3
    assert top["planned"] == 3
    assert top["fraction"] == 1.0
    low, high = top["ci95"]
    assert low < top["fraction"] <= high
    with pytest.raises(InputError, match="the ceiling is of a perturbed study"):
        ceiling(plan_study(rig, "swingup", "global", n=1, seed=0), progress=False)


def test_the_ceiling_flag_is_refused_beside_another_study(capsys):
    from tests.conftest import cli_error

    argv = ["sweep", "unam_double_pendulum", "--design", "pole_placement_digital"]
    line = cli_error(capsys, [*argv, "--study", "trials", "--n", "1", "--ceiling"])
    assert "--ceiling applies to --study perturbed; got 'trials'" in line

"""The batched runner: a batch's members are the runs they would be alone, bit for bit; runs
that fail stop alone, marked with why and when; memory stays what the study keeps."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

from pendsim import rigs
from pendsim.designs import designs_for
from pendsim.errors import InputError
from pendsim.simulate import (
    Criteria,
    Disturbance,
    Runs,
    Sensing,
    simulate,
    simulate_batch,
)
from tests.conftest import draw_params

UNAM = rigs.get("unam_double_pendulum")
CART = rigs.get("cartpole")


@cache
def _law(system: str, design: str):
    return designs_for(system)[design].law


def _unam_runs(n: int) -> Runs:
    # everything that can differ between runs differs: start, parameters (so encoders and
    # limits), reading noise, delay, input noise, a kick, the seed
    rng = np.random.default_rng(3)
    starts = [
        UNAM.from_report([np.pi + d1, 0.0, np.pi + d2, 0.0])
        for d1, d2 in rng.uniform(-0.06, 0.06, (n, 2))
    ]
    models = [UNAM.build_model(draw_params(UNAM, seed)) for seed in range(n)]
    kicks = [
        (Disturbance("elbow", 0.1 + 0.01 * i, 0.002 * (i % 3), 0.007),) if i % 2 else ()
        for i in range(n)
    ]
    return Runs.of(
        models,
        starts,
        noise_std=rng.uniform(0, 2e-3, (n, 2)),
        delay_samples=np.arange(n) % 3,
        input_noise_std=rng.uniform(0, 0.5, n),
        seeds=rng.integers(0, 2**31, n),
        disturbances=kicks,
    )


def _same(a, b) -> None:
    np.testing.assert_array_equal(a, b)


@pytest.mark.slow
def test_each_member_of_a_batch_is_the_run_it_would_be_alone():
    # rollout (2 threads, several models) for the batch, mj_step for each run alone: the
    # same numbers, sample by sample, bit for bit
    law = _law("unam_double_pendulum", "pole_placement_digital")
    runs = _unam_runs(6)
    batch = simulate_batch(runs, law, duration=1.0, record=1, threads=2)
    for i in range(runs.n):
        alone = simulate_batch(runs.take([i]), law, duration=1.0, record=1)
        _same(batch.trajectory(i).data, alone.trajectory(0).data)
        _same(batch.final_state[i], alone.final_state[0])
        assert batch.peak_input[i] == alone.peak_input[0]
        assert batch.saturated[i] == alone.saturated[0]


@pytest.mark.slow
def test_a_batch_is_its_runs_alone_while_dry_friction_and_an_end_stop_act():
    # The runner's promise holds with MuJoCo's constraint solver at work: dry friction on
    # both cart-pole joints (frictionloss, a constraint row every step) and the cart pushed
    # against its end stop (a joint limit) by the report's unknown 7 V from t = 1 s, with no
    # criteria stopping the runs there. Batch (rollout, 2 threads, four models) and each run
    # alone (mj_step) agree bit for bit, sample by sample.
    law = _law("cartpole", "servo")
    frictions = [(0.05, 0.0005), (0.1, 0.001), (0.2, 0.002), (0.0, 0.0)]
    models = [CART.build_model(CART.Params(fc_cart=c, fc_pivot=p)) for c, p in frictions]
    starts = [CART.from_report([0.02 * i, 0.0, 0.05 - 0.02 * i, 0.0]) for i in range(4)]
    runs = Runs.of(models, starts, noise_std=(1e-5, 1e-3), seeds=[1, 2, 3, 4])

    def push(t: float) -> float:
        return 7.0 if t >= 1.0 else 0.0

    batch = simulate_batch(runs, law, duration=2.5, record=1, threads=2, input_offset=push)
    for i in range(runs.n):
        alone = simulate_batch(runs.take([i]), law, duration=2.5, record=1, input_offset=push)
        _same(batch.trajectory(i).data, alone.trajectory(0).data)
    # the constraints did act: every cart sat on its stop (within 1 mm, MuJoCo's soft limit)
    # for a good part of the last second, and dry friction changed the motion
    half = CART.Params().travel / 2
    for i in range(runs.n):
        run = batch.trajectory(i)
        on_stop = np.abs(run["slider"][run["time"] >= 1.5]) >= half - 1e-3
        assert on_stop.mean() > 0.5, i
    same_start = simulate_batch(
        Runs.of([models[0], models[3]], [starts[0]] * 2, noise_std=(1e-5, 1e-3), seeds=[1, 1]),
        law,
        duration=1.0,
        record=1,
    )
    rubbed = same_start.trajectory(0)["hinge"] - same_start.trajectory(1)["hinge"]
    assert np.max(np.abs(rubbed)) > 1e-4  # rad: 0.05 N on the rail moves the pole


def test_simulate_is_the_batch_of_one():
    law = _law("unam_double_pendulum", "pole_placement_digital")
    x0 = UNAM.from_report([np.pi - 0.05, 0.0, np.pi, 0.0])
    sensing = Sensing(noise_std=1e-3, delay_samples=2)
    kick = [Disturbance("shoulder", 0.2, 0.01, 0.01)]
    run = simulate(
        UNAM.build_model(), law, x0, duration=0.5, sensing=sensing, disturbances=kick, seed=9
    )
    runs = Runs.of(
        UNAM.build_model(), [x0, x0], sensing=sensing, seeds=[9, 10], disturbances=[kick, kick]
    )
    batch = simulate_batch(runs, law, duration=0.5, record=1, threads=2)
    _same(batch.trajectory(0).data, run.data)
    assert not np.array_equal(batch.trajectory(1).data, run.data)  # another seed, other noise


@pytest.mark.parametrize("design", ["lqg", "swingup_energy", "swingup", "pid"])
def test_cart_laws_of_every_kind_batch_exactly(design):
    # observer with integrator (current form), the switch with its pump, the switch with its
    # plan tracker, the PID
    law = _law("cartpole", design)
    starts = [CART.from_report([0.01 * i, 0.0, 0.04 - 0.02 * i, 0.0]) for i in range(4)]
    if design.startswith("swingup"):
        starts = [CART.from_report([0.0, 0.0, np.pi - 0.01 * i, 0.0]) for i in range(4)]
    runs = Runs.of(CART.build_model(), starts, noise_std=(1e-5, 1e-3), seeds=5)
    batch = simulate_batch(runs, law, duration=0.3, record=7, threads=2)
    for i in range(runs.n):
        alone = simulate_batch(runs.take([i]), law, duration=0.3, record=7)
        _same(batch.trajectory(i).data, alone.trajectory(0).data)


def test_a_failing_member_stops_alone_and_poisons_nothing():
    law = _law("unam_double_pendulum", "pole_placement_digital")
    good = UNAM.from_report([np.pi - 0.05, 0.0, np.pi, 0.0])
    falling = UNAM.from_report([np.pi - 1.2, 0.0, np.pi, 0.0])  # far beyond the design
    wild = good.copy()
    wild[2] = 500.0  # rad/s: diverged from the first sample
    x_op = UNAM.equilibrium_state()
    criteria = Criteria(
        target=x_op, joints=("shoulder", "elbow"), settle_band=0.02, fail_band=np.pi / 2
    )
    runs = Runs.of(UNAM.build_model(), [good, falling, wild, good], seeds=[1, 2, 3, 1])
    batch = simulate_batch(runs, law, duration=3.0, criteria=criteria, record=1, threads=2)
    assert list(batch.status) == ["ran", "left_band", "diverged", "ran"]
    assert batch.stop_time[2] == 0.0
    assert 0.0 < batch.stop_time[1] < 3.0
    assert np.isnan(batch.stop_time[[0, 3]]).all()
    # the two good runs are one and the same run, and each is what it would be alone
    alone = simulate_batch(runs.take([0]), law, duration=3.0, criteria=criteria, record=1)
    for i in (0, 3):
        _same(batch.trajectory(i).data, alone.trajectory(0).data)
    assert batch.succeeded.tolist() == [True, False, False, True]
    # a stopped run's record ends where it stopped
    assert batch.trajectory(1)["time"][-1] == batch.stop_time[1]


def test_a_cart_at_its_end_stop_is_stopped_there():
    law = _law("cartpole", "servo")
    x0 = CART.from_report([0.05, 0.0, 0.05, 0.0])
    criteria = Criteria(target=CART.equilibrium_state(), joints=("hinge",), settle_band=0.01)
    runs = Runs.of(CART.build_model(), [x0, x0])
    result = simulate_batch(
        runs,
        law,
        duration=4.0,
        criteria=criteria,
        threads=2,
        input_offset=lambda t: 7.0 if t >= 1.0 else 0.0,  # the report's unknown 7 V
    )
    assert list(result.status) == ["end_stop", "end_stop"]
    half = CART.Params().travel / 2
    assert np.all(np.abs(result.final_state[:, 0]) >= half - 1e-3)


def test_settling_time_is_when_the_joints_last_entered_the_band():
    law = _law("unam_double_pendulum", "pole_placement_digital")
    x0 = UNAM.from_report([np.pi - 0.05, 0.0, np.pi, 0.0])
    criteria = Criteria(
        target=UNAM.equilibrium_state(), joints=("shoulder", "elbow"), settle_band=0.02
    )
    result = simulate_batch(
        Runs.of(UNAM.build_model(), [x0, x0]), law, duration=4.0, criteria=criteria, record=1
    )
    run = result.trajectory(0)
    deviation = np.maximum(np.abs(run["shoulder"] - np.pi), np.abs(run["elbow"]))
    outside = np.flatnonzero(deviation > 0.02)
    assert result.settling_time[0] == run["time"][outside[-1] + 1]
    assert result.final_error[0] == pytest.approx(deviation[-1], abs=1e-15)


def test_outcomes_alone_keep_no_trajectory():
    law = _law("unam_double_pendulum", "pole_placement_digital")
    x0 = UNAM.from_report([np.pi - 0.05, 0.0, np.pi, 0.0])
    result = simulate_batch(Runs.of(UNAM.build_model(), [x0] * 3), law, duration=0.2)
    assert result.trajectories is None
    with pytest.raises(InputError, match="nothing was recorded"):
        result.trajectory(0)
    decimated = simulate_batch(Runs.of(UNAM.build_model(), [x0] * 3), law, duration=0.2, record=10)
    assert decimated.trajectories.shape[:2] == (3, 0.2 / 0.005 // 10 + 1)


def test_batch_inputs_are_checked():
    law = _law("unam_double_pendulum", "pole_placement_digital")
    model = UNAM.build_model()
    x0 = [np.zeros(4)] * 2
    with pytest.raises(InputError, match=r"models has 3 entries; x0 gives 2 runs"):
        Runs.of([model] * 3, x0)
    with pytest.raises(InputError, match=r"noise_std has shape \(3,\); expected \(2, 2\)"):
        Runs.of(model, x0, noise_std=[1, 2, 3])
    with pytest.raises(InputError, match=r"delay_samples must be whole numbers >= 0"):
        Runs.of(model, x0, delay_samples=-1)
    with pytest.raises(InputError, match=r"record must be a whole number of samples >= 1"):
        simulate_batch(Runs.of(model, x0), law, duration=0.1, record=0)
    with pytest.raises(InputError, match=r"threads must be a whole number >= 1"):
        simulate_batch(Runs.of(model, x0), law, duration=0.1, threads=0)
    with pytest.raises(InputError, match=r"criteria name unknown joints \['wrist'\]"):
        simulate_batch(
            Runs.of(model, x0),
            law,
            duration=0.1,
            criteria=Criteria(target=np.zeros(4), joints=("wrist",), settle_band=0.1),
        )

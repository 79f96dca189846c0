"""Every documented design of every rig: the law it runs follows the contract, batches
included, and says what it reads."""

from __future__ import annotations

import dataclasses
from functools import cache

import numpy as np
import pytest

from pendsim import rigs
from pendsim.declarations import Kalman
from pendsim.designs import designs_for
from pendsim.errors import InputError
from tests.conftest import assert_same_state, state_row, step_batch_and_each

BATCH = 5


@cache
def _designs(system: str):
    return designs_for(system)


RUNNABLE = [
    (system, name)
    for system in rigs.RIGS
    for name, design in _designs(system).items()
    if design.law is not None
]


@pytest.mark.parametrize(("system", "name"), RUNNABLE)
def test_a_batch_of_runs_steps_like_its_members_one_by_one(system, name):
    module = rigs.get(system)
    law = _designs(system)[name].law
    assert law.signals.outputs == module.sensors
    assert law.signals.inputs == (module.actuator,)
    x_op = module.equilibrium_state()
    y_op = module.readings(x_op)  # the encoders read the joint positions (rates: velocities)
    rng = np.random.default_rng(4)
    batch, singles = law.initial_state(BATCH), [law.initial_state() for _ in range(BATCH)]
    for _ in range(25):
        y = y_op + rng.normal(scale=0.05, size=(BATCH, len(y_op)))
        r = rng.normal(scale=0.01, size=BATCH)
        batch, _, _ = step_batch_and_each(law, batch, singles, y, r)
    for i in range(BATCH):
        assert_same_state(state_row(batch, i), singles[i])


@pytest.mark.parametrize("noise", [(1.0, 1.0), (1.0, 1.0, 0.0, 1.0), (1.0, 1.0, float("nan"), 1.0)])
def test_a_kalman_filter_takes_one_variance_or_a_positive_one_per_reading(noise):
    rig = rigs.get("dfki_pendubot")
    lqg = next(d for d in rig.designs if d.name == "lqg")
    bad = dataclasses.replace(lqg, estimator=Kalman(process_noise=1.0, measurement_noise=noise))
    changed = dataclasses.replace(rig, designs=tuple(bad if d is lqg else d for d in rig.designs))
    expected = (
        r"^measurement_noise must be one positive variance or one per reading "
        r"\(shoulder_encoder, elbow_encoder, shoulder_rate, elbow_rate\); got \(.*\)$"
    )
    with pytest.raises(InputError, match=expected):
        designs_for(changed)


@pytest.mark.parametrize("delay", [0.003, -0.002])
def test_a_kalman_filters_delay_is_whole_periods(delay):
    # the pendubot's period is 2 ms: 3 ms is no whole number of samples, nor is a negative age
    rig = rigs.get("dfki_pendubot")
    lqg = next(d for d in rig.designs if d.name == "lqg")
    bad = dataclasses.replace(lqg, estimator=Kalman(process_noise=1.0, delay=delay))
    changed = dataclasses.replace(rig, designs=tuple(bad if d is lqg else d for d in rig.designs))
    expected = rf"^a Kalman filter's delay must be whole periods of 0\.002 s; got {delay}$"
    with pytest.raises(InputError, match=expected):
        designs_for(changed)

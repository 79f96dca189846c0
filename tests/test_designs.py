"""Every documented design of every rig: the law it runs follows the contract, batches
included, and says what it reads."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

from pendsim import rigs
from pendsim.designs import designs_for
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

"""The readings' age found on line (controllers.age.ReadingAge), on a linear model where every
fact is exact: the age found, the present handed on, fresh readings kept fresh under a model
error, batch = alone, and bad input refused in one line."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from controllers.age import ReadingAge
from controllers.exceptions import InputError
from controllers.laws import Signals, Step, batch_size, matvec

DT = 0.002
# an upright pendulum's linearisation (angle, rate; ω² = 40 /s²) one period on by forward Euler:
# this map is both the plant and the model
A = np.array([[1.0, DT], [40.0 * DT, 1.0]])
B = np.array([0.0, 20.0 * DT])
SIGNALS = Signals(outputs=("angle", "rate"), inputs=("u",), estimates=("angle", "rate"))
LONGEST = 12


def _predict(x: np.ndarray, u: np.ndarray, gain: float = 1.0) -> np.ndarray:
    return matvec(A, x) + gain * np.asarray(u)[:, None] * B


@dataclass(frozen=True)
class _Schedule:
    # a test double: plays an input schedule and reports as its estimate the readings it was
    # handed (what ReadingAge made of the late ones)
    inputs: np.ndarray
    dt: float = DT
    signals: Signals = SIGNALS

    def initial_state(self, batch=None):
        return np.zeros(()) if batch is None else np.zeros(batch)

    def prediction(self, state):
        return np.full((*np.shape(state), 2), np.nan)

    def seeded_state(self, estimate):
        return self.initial_state(batch_size(estimate))

    def linear(self):
        return None

    def step(self, state, y, r=0.0):
        k = np.asarray(state).astype(int)
        return Step(state + 1, self.inputs[k][..., None], np.array(y, dtype=float))


def _aged(inputs, **options) -> ReadingAge:
    kwargs = {
        "C": np.eye(2),
        "predict": _predict,
        "weights": np.array([0.0, 1.0]),
        "longest": LONGEST,
        "memory": np.inf,
        "margin": 0.05,
    }
    kwargs.update(options)
    return ReadingAge(law=_Schedule(inputs), **kwargs)


def _run(law: ReadingAge, late: int, samples: int, gain: float = 1.0):
    # the plant (its input ``gain`` times the model's), read ``late`` samples late (the start
    # state until then); returns the ages in use, what the law was handed and the true states
    x = np.array([0.01, 0.0])
    states, ages, handed = [x], [], []
    state = law.initial_state()
    for k in range(samples):
        y = states[max(k - late, 0)]
        state, u, seen = law.step(state, y)
        ages.append(int(state.age))
        handed.append(seen)
        x = _predict(x[None], u, gain)[0]
        states.append(x)
    return np.array(ages), np.array(handed), np.array(states[:-1])


@pytest.mark.parametrize("late", [0, 1, 7, LONGEST])
def test_the_age_is_found_and_the_law_is_handed_the_present(late):
    # White inputs: a wrong age's one-period prediction misses by B·(u(t−1−d) − u(t−1−d')), the
    # true age's by round-off only, so every wrong score is far above the true one (under any
    # margin) within a few samples of the first input's arrival; the age moves once LONGEST + 1
    # samples are scored (the first sample has no previous one), and not before. From then the
    # readings handed on are the true present state, predicted across the late inputs by the
    # (exact) model: equal to round-off, 1e-12 against states the unstable map grows to 5–19
    # (measured exactly equal: the plant's products, in the same order).
    inputs = np.random.default_rng(late).uniform(-1, 1, 400)
    ages, handed, states = _run(_aged(inputs), late, 400)
    assert np.all(ages[: LONGEST + 1] == 0), ages
    found = max(late + 5, LONGEST + 1)
    assert np.all(ages[found:] == late), ages
    np.testing.assert_allclose(handed[found:], states[found:], rtol=0, atol=1e-12)


def test_fresh_readings_stay_fresh_with_the_model_ten_percent_off():
    # The plant's input 10 % stronger than the model's, readings fresh: age 0 misses by
    # 0.1·B·u(t−1), a wrong age d by B·(1.1·u(t−1) − u(t−1−d)); with white inputs of variance σ²
    # the scores grow as 0.01·σ² against (1.21 + 1)·σ² per sample, never under half: the age
    # stays 0 and the law reads the readings themselves.
    inputs = np.random.default_rng(3).uniform(-1, 1, 400)
    ages, handed, states = _run(_aged(inputs), 0, 400, gain=1.1)
    assert np.all(ages == 0)
    np.testing.assert_array_equal(handed, states)


def test_a_batch_reproduces_its_members():
    inputs = np.random.default_rng(5).uniform(-1, 1, 60)
    law = _aged(inputs)
    lates = [0, 3, 9]
    alone = [_run(law, late, 60) for late in lates]
    x = np.tile([0.01, 0.0], (3, 1))
    history, state, handed = [x], law.initial_state(3), []
    for k in range(60):
        y = np.stack([history[max(k - late, 0)][i] for i, late in enumerate(lates)])
        state, u, seen = law.step(state, y)
        handed.append(seen)
        history.append(_predict(history[-1], u[:, 0]))
    for i, (_, one, _) in enumerate(alone):
        np.testing.assert_array_equal(np.array(handed)[:, i], one)


@pytest.mark.parametrize(
    ("option", "value", "named"),
    [
        ("C", np.ones((2, 3)), "C must be an invertible (2, 2)"),
        ("C", np.ones((2, 2)), "C must be an invertible (2, 2)"),
        ("weights", np.array([0.0, -1.0]), "weights must be 2 values >= 0"),
        ("weights", np.zeros(2), "weights must be 2 values >= 0"),
        ("longest", -1, "longest"),
        ("longest", 2.5, "longest"),
        ("memory", DT / 2, "memory must be a time constant of at least one period"),
        ("memory", float("nan"), "memory must be a time constant of at least one period"),
        ("margin", 1.0, "margin must be a score ratio in (0, 1)"),
        ("margin", 0.0, "margin must be a score ratio in (0, 1)"),
    ],
)
def test_bad_options_are_refused_in_one_line(option, value, named):
    with pytest.raises(InputError) as error:
        _aged(np.zeros(3), **{option: value})
    assert named in str(error.value)
    assert "\n" not in str(error.value)

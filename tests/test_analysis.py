"""controllers.analysis against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from controllers import DimensionError, analyze, condition_number

# Closed forms computed by hand; eigen and SVD routines are backward stable: a few ulps.
RTOL = 1e-12


def test_double_integrator_is_controllable_and_observable_from_position():
    a = [[0.0, 1.0], [0.0, 0.0]]
    b = [[0.0], [1.0]]
    result = analyze(a, b, [[1.0, 0.0]])
    assert result.controllable
    assert result.observable
    # ctrb = [[0, 1], [1, 0]]: orthogonal, condition 1
    assert result.controllability_condition == pytest.approx(1.0, rel=RTOL)
    np.testing.assert_allclose(result.eigenvalues, [0.0, 0.0], atol=RTOL)
    (channel,) = result.channels
    assert channel.zeros.size == 0  # 1/s²
    np.testing.assert_allclose(np.sort_complex(channel.poles), [0.0, 0.0], atol=1e-8)


def test_velocity_output_cannot_see_position():
    result = analyze([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], [[0.0, 1.0]])
    assert result.controllable
    assert not result.observable
    assert result.observability_rank == 1
    assert result.observability_condition == float("inf")


def test_uncontrollable_mode_is_reported_with_its_rank():
    # two identical decoupled integrators driven by one input in parallel
    result = analyze(np.diag([-1.0, -1.0]), [[1.0], [1.0]], np.eye(2))
    assert not result.controllable
    assert result.controllability_rank == 1


def test_channel_zero_of_a_known_transfer_function():
    # G(s) = (s + 3) / ((s + 1)(s + 2)) in controllable canonical form
    a = [[0.0, 1.0], [-2.0, -3.0]]
    b = [[0.0], [1.0]]
    c = [[3.0, 1.0]]
    (channel,) = analyze(a, b, c, input_names=["u"], output_names=["y"]).channels
    np.testing.assert_allclose(channel.zeros.real, [-3.0], rtol=1e-9)
    poles = channel.poles.real
    for expected in (-1.0, -2.0):  # nearest-neighbour match, not sorting
        assert np.min(np.abs(poles - expected)) < 1e-9
    assert (channel.input_name, channel.output_name) == ("u", "y")


def test_discrete_unstable_modes_are_outside_the_unit_circle():
    result = analyze(np.diag([1.2, 0.5]), [[1.0], [1.0]], [[1.0, 1.0]], dt=0.01)
    np.testing.assert_allclose(result.unstable_eigenvalues, [1.2], rtol=RTOL)


def test_condition_number_closed_form():
    assert condition_number(np.diag([4.0, 0.5])) == pytest.approx(8.0, rel=RTOL)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (([[0, 1]], [[0]], [[1, 0]]), r"A must be square; got 1×2"),
        ((np.eye(4), np.ones((3, 1)), np.eye(4)), r"B has 3 rows; A is 4×4"),
        ((np.eye(2), np.ones((2, 1)), np.ones((1, 3))), r"C has 3 columns; A is 2×2"),
        (
            (np.eye(2), np.ones((2, 1)), np.ones((1, 2)), np.ones((2, 2))),
            r"D is 2×2; C and B make it 1×1",
        ),
    ],
)
def test_shape_errors_say_expected_versus_found(args, message):
    with pytest.raises(DimensionError, match=message):
        analyze(*args)


def test_bad_values_and_names():
    with pytest.raises(ValueError, match=r"A must be finite"):
        analyze([[np.nan]], [[1.0]], [[1.0]])
    with pytest.raises(ValueError, match=r"dt must be None \(continuous\) or a positive"):
        analyze([[1.0]], [[1.0]], [[1.0]], dt=0.0)
    with pytest.raises(ValueError, match=r"output_names has 2 names; C has 1 rows"):
        analyze([[1.0]], [[1.0]], [[1.0]], output_names=["a", "b"])

"""Parameter sets: documented values, units, and every way of getting one wrong."""

from __future__ import annotations

import dataclasses
import math

import pytest

from pendsim import rigs
from tests.conftest import SYSTEM_NAMES


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_params_are_frozen_and_have_units(system):
    params = rigs.get(system).Params()
    with pytest.raises(dataclasses.FrozenInstanceError):
        params.g = 1.0
    for name, _value, unit, doc in params.table():
        assert doc, f"{system}.{name} has no meaning written"
        assert isinstance(unit, str)


def test_documented_values_are_the_sheets():
    # A few spot values straight from the reports (docs/rigs.md), typed once here on purpose:
    # the parameter sets must hold the documents' numbers.
    assert rigs.get("cartpole").Params().Kp == 0.0494
    assert rigs.get("double_cartpole").Params().L2 == 0.4
    unam = rigs.get("unam_double_pendulum").Params()
    assert (unam.ka, unam.kb, unam.R, unam.g) == (0.07467, 0.0567, 15.917, 9.78)
    assert unam.damping_convention == "relative"


@pytest.mark.parametrize(
    ("system", "changes", "message"),
    [
        ("cartpole", {"m": -0.5}, r"parameter m must be > 0"),
        ("cartpole", {"l": 0.0}, r"parameter l must be > 0"),
        ("cartpole", {"R": math.nan}, r"parameter R must be finite"),
        ("cartpole", {"B": -1e-4}, r"parameter B must be >= 0"),
        ("cartpole", {"pivot_encoder_ppr": 0}, r"pivot_encoder_ppr must be an integer >= 1"),
        ("double_cartpole", {"L1": -0.2}, r"parameter L1 must be > 0"),
        ("double_cartpole", {"m2": math.inf}, r"parameter m2 must be finite"),
        ("unam_double_pendulum", {"R": 0.0}, r"parameter R must be > 0"),
        (
            "unam_double_pendulum",
            {"damping_convention": "both"},
            r"damping_convention must be one of relative, absolute",
        ),
        ("unam_double_pendulum", {"m1": "heavy"}, r"parameter m1 must be a real number"),
    ],
)
def test_unphysical_values_raise_naming_the_parameter(system, changes, message):
    with pytest.raises(ValueError, match=message):
        rigs.get(system).Params().replace(**changes)


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_unknown_parameter_lists_the_valid_ones(system):
    params = rigs.get(system).Params()
    with pytest.raises(ValueError, match=r"unknown parameter 'mass'; expected one of: .*g"):
        params.replace(mass=1.0)
    with pytest.raises(ValueError, match=r"unknown parameter 'mass'"):
        params.replace_from_strings({"mass": "1"})


def test_parameters_from_text():
    params = (
        rigs.get("unam_double_pendulum")
        .Params()
        .replace_from_strings(
            {"m1": "0.07", "damping_convention": "absolute", "encoder_cpr": "2400"}
        )
    )
    assert (params.m1, params.damping_convention, params.encoder_cpr) == (0.07, "absolute", 2400)
    with pytest.raises(ValueError, match=r"parameter m1 must be a number; got 'abc'"):
        rigs.get("unam_double_pendulum").Params().replace_from_strings({"m1": "abc"})
    with pytest.raises(ValueError, match=r"encoder_cpr must be an integer; got '1.5'"):
        rigs.get("unam_double_pendulum").Params().replace_from_strings({"encoder_cpr": "1.5"})


def test_unknown_system_lists_the_valid_ones():
    with pytest.raises(ValueError, match=r"unknown rig 'pendulum'; expected one of: cartpole"):
        rigs.get("pendulum")


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_unknown_equilibrium_lists_the_valid_ones(system):
    module = rigs.get(system)
    with pytest.raises(ValueError, match=r"unknown equilibrium 'sideways'.*expected one of"):
        module.equilibrium_state("sideways")

"""MuJoCo against the independent Euler–Lagrange models of every rig: f, A, B, sampled data,
energy. (Each rig's own comparisons, e.g. the UNAM free response, are in tests/rigs/.)"""

from __future__ import annotations

import control
import mujoco
import numpy as np
import pytest
from scipy.linalg import expm

from pendsim import NotAnEquilibriumError, linearize, linearize_rig, rigs
from pendsim.mjstate import get_state, set_state
from tests.conftest import ALL_PARAM_CASES, EQUILIBRIA, random_state

# A and B: central differences are good to ~1e-9 relative (pendsim.linearization.EPS), and MuJoCo's
# point masses carry 1e-12 kg·m² of rotational inertia, < 1e-8 of the smallest m·l² even at
# −30 % draws. Entries are compared relative to the matrix's largest entry.
LIN_RTOL = 1e-7
# qacc: no differencing, only the point-mass inertia (< 1e-8 relative) and rounding.
QACC_RTOL = 1e-7
# Energy of the undamped, unforced rigs over 10 s with RK4 at 1 ms, relative to the motion's
# potential-energy swing. A priori RK4's state error is ~(ω·h)⁴·ω·t ≈ 1e-6 for ω ≈ 10 rad/s;
# the energy error on these smooth motions is far smaller (measured ~1e-9). 1e-8 keeps a
# margin of 3–10 and still catches real dissipation: b = 1e-7 N·m·s/rad would exceed it.
ENERGY_RTOL = 1e-8


def _assert_matrix_close(actual, expected, rtol, what):
    scale = np.max(np.abs(expected))
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * scale, err_msg=what)


@pytest.mark.parametrize(("system", "equilibrium"), EQUILIBRIA)
@pytest.mark.parametrize("case", range(4), ids=["default", "draw0", "draw1", "draw2"])
def test_continuous_linearisation_matches_analytic(system, equilibrium, case):
    from tests.conftest import param_cases

    module = rigs.get(system)
    _, params = param_cases(module)[case]
    lin = linearize_rig(module, at=equilibrium, params=params)
    a_ref, b_ref = module.analytic_linearization(lin.x0, 0.0, params)
    _assert_matrix_close(lin.A, a_ref, LIN_RTOL, "A")
    _assert_matrix_close(lin.B, b_ref, LIN_RTOL, "B")
    assert lin.is_equilibrium


@pytest.mark.parametrize(("system", "params"), ALL_PARAM_CASES)
def test_mujoco_qacc_matches_analytic_f_at_random_states(system, params):
    module = rigs.get(system)
    model = module.build_model(params)
    data = mujoco.MjData(model)
    analytic = module.analytic_model(params)
    rng = np.random.default_rng(11)
    low, high = model.actuator(module.actuator).ctrlrange
    for _ in range(25):
        x = random_state(module, model, rng)
        u = rng.uniform(low, high)
        set_state(model, data, x, [u])
        mujoco.mj_forward(model, data)
        n = len(module.joint_names)
        xdot_mujoco = np.concatenate([x[n:], [data.joint(j).qacc[0] for j in module.joint_names]])
        expected = analytic.f(module.to_report(x), u)
        actual = module.report_map.matrix @ xdot_mujoco
        np.testing.assert_allclose(
            actual, expected, rtol=QACC_RTOL, atol=QACC_RTOL * np.max(np.abs(expected))
        )


# Dry friction on every joint of each rig (about a tenth of what moves it: the motor's or the
# cart force's scale), and sliding states: every joint at 0.3–2 (rad or m)/s.
DRY = {
    "cartpole": {"fc_cart": 0.2, "fc_pivot": 0.002},
    "double_cartpole": {"fc_cart": 0.5, "fc1": 0.01, "fc2": 0.005},
    "unam_double_pendulum": {"fc1": 0.003, "fc2": 0.0005},
}


@pytest.mark.parametrize("system", list(DRY))  # the rigs whose dry friction is MuJoCo's
def test_dry_friction_while_sliding_is_the_twins_coulomb_law(system):
    # MuJoCo's frictionloss (a bounded soft constraint, see pendsim.rigs._mjcf) against
    # the twin's ideal −fc·sign(joint rate): equal while every joint slides, to the same
    # floor as without friction; and the friction does act (the frictionless twin differs).
    module = rigs.get(system)
    params = module.Params().replace(**DRY[system])
    model = module.build_model(params)
    data = mujoco.MjData(model)
    twin, bare = module.analytic_model(params), module.analytic_model()
    rng = np.random.default_rng(5)
    n = len(module.joints)
    for _ in range(20):
        x = random_state(module, model, rng)
        x[n:] = rng.uniform(0.3, 2.0, n) * rng.choice([-1.0, 1.0], n)
        u = rng.uniform(-1.0, 1.0)
        set_state(model, data, x, [u])
        mujoco.mj_forward(model, data)
        xdot = np.concatenate([x[n:], [data.joint(j).qacc[0] for j in module.joint_names]])
        actual = module.report_map.matrix @ xdot
        expected = twin.f(module.to_report(x), u)
        scale = np.max(np.abs(expected))
        np.testing.assert_allclose(actual, expected, rtol=QACC_RTOL, atol=QACC_RTOL * scale)
        assert np.max(np.abs(bare.f(module.to_report(x), u) - expected)) > 1e-3 * scale


@pytest.mark.parametrize("system", list(DRY))
def test_the_linearisation_leaves_dry_friction_out_as_the_twin_does(system):
    # At rest dry friction is a constraint holding the joint; finite differences through it
    # would see its reference damping (300–5000 /s). Left out, the linear model with friction
    # is the frictionless one, exactly, and the model passed in keeps its friction.
    module = rigs.get(system)
    params = module.Params().replace(**DRY[system])
    model = module.build_model(params)
    x0 = module.equilibrium_state(module.default_equilibrium)
    with_friction = linearize(model, x0, np.zeros(model.nu))
    bare = linearize_rig(module)
    np.testing.assert_array_equal(with_friction.A, bare.A)
    np.testing.assert_array_equal(with_friction.B, bare.B)
    assert not model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS


def test_dry_friction_holds_a_joint_at_rest_below_its_breakaway():
    # What the twin's ideal law cannot do (it is zero at rest): the UNAM arm hanging at rest
    # with a motor torque of half the shoulder's dry friction does not move.
    module = rigs.get("unam_double_pendulum")
    params = module.Params(fc1=0.01)
    volts = 0.5 * params.fc1 * params.R / params.ka  # τ = (ka/R)·V at rest
    model = module.build_model(params)
    data = mujoco.MjData(model)
    set_state(model, data, np.zeros(4), [volts])
    for _ in range(1000):  # 1 s
        mujoco.mj_step(model, data)
    # the soft constraint lets it creep (about 2 mrad in 1 s), under one 0.3° count (5.2 mrad)
    count = module.encoder_resolutions(params)["shoulder_encoder"]
    assert abs(data.joint("shoulder").qpos[0]) < count
    free = module.build_model()
    data = mujoco.MjData(free)
    set_state(free, data, np.zeros(4), [volts])
    for _ in range(1000):
        mujoco.mj_step(free, data)
    assert abs(data.joint("shoulder").qpos[0]) > 1e-2  # without it the same torque turns it


def _rk4_zoh(a: np.ndarray, b: np.ndarray, h: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    # RK4 on ẋ = A·x + B·u with u held, N steps of h: x⁺ = R(hA)·x + h·S(hA)·B·u.
    z = h * a
    eye = np.eye(len(a))
    r = eye + z + z @ z / 2 + z @ z @ z / 6 + z @ z @ z @ z / 24
    s = eye + z / 2 + z @ z / 6 + z @ z @ z / 24
    phi, gamma = eye, np.zeros_like(b)
    for _ in range(n):
        phi, gamma = r @ phi, r @ gamma + h * s @ b
    return phi, gamma


# MuJoCo's N-step map against the exact RK4 map of the analytic linear model: only the
# finite differences and the point-mass inertia separate them.
SAMPLED_RTOL = 1e-7


@pytest.mark.parametrize(("system", "equilibrium"), EQUILIBRIA)
@pytest.mark.parametrize("steps", [1, 5])
def test_sampled_model_matches_zoh_discretisation(system, equilibrium, steps):
    # one and five physics steps (1 and 5 ms on every rig stepping at 1 ms)
    module = rigs.get(system)
    h = module.build_model().opt.timestep
    dt = steps * h
    lin = linearize_rig(module, at=equilibrium, dt=dt)
    a_c, b_c = module.analytic_linearization(lin.x0, 0.0)
    exact = control.c2d(control.ss(a_c, b_c, np.eye(len(a_c)), 0), dt, method="zoh")
    phi_rk4, gamma_rk4 = _rk4_zoh(a_c, b_c, h, steps)
    _assert_matrix_close(lin.A, phi_rk4, SAMPLED_RTOL, "A vs RK4 map")
    _assert_matrix_close(lin.B, gamma_rk4, SAMPLED_RTOL, "B vs RK4 map")
    # Against c2d(ZOH): RK4's own truncation, computed from the model, is the bound (with a
    # factor 2 for the differencing on top). It is largest for the cart-pole, whose belt-drive
    # pole at −536 /s gives h·λ ≈ 0.54.
    bound_a = 2 * np.max(np.abs(phi_rk4 - exact.A)) + SAMPLED_RTOL
    bound_b = 2 * np.max(np.abs(gamma_rk4 - exact.B)) + SAMPLED_RTOL * np.max(np.abs(exact.B))
    assert np.max(np.abs(lin.A - exact.A)) <= bound_a
    assert np.max(np.abs(lin.B - exact.B)) <= bound_b
    np.testing.assert_allclose(expm(a_c * dt), exact.A, rtol=1e-10, atol=1e-12)


def _simulate(model: mujoco.MjModel, x0: np.ndarray, duration: float) -> np.ndarray:
    data = mujoco.MjData(model)
    set_state(model, data, x0, np.zeros(model.nu))
    mujoco.mj_forward(model, data)
    states = [get_state(model, data)]
    for _ in range(round(duration / model.opt.timestep)):
        mujoco.mj_step(model, data)
        states.append(get_state(model, data))
    return np.array(states)


def _energy(model: mujoco.MjModel, x: np.ndarray) -> float:
    data = mujoco.MjData(model)
    set_state(model, data, x, np.zeros(model.nu))
    mujoco.mj_forward(model, data)
    return float(data.energy.sum())


CONSERVATIVE = {  # undamped, unactuated variants and a start that stays inside the rail
    # the cart swings as −m·l/(M+m)·sin θ about its start: from −0.1 m it stays within ±0.1 m
    "cartpole": ({"B": 0.0, "Kb": 0.0}, {"hinge": np.pi - 0.3, "slider": -0.1}),
    "double_cartpole": ({}, {"hinge_1": np.pi - 0.4, "hinge_2": 0.6, "slider": 0.0}),
    "unam_double_pendulum": ({"b1": 0.0, "b2": 0.0, "kb": 0.0}, {"shoulder": 1.5, "elbow": -1.0}),
}


@pytest.mark.parametrize("system", list(CONSERVATIVE))
def test_energy_is_conserved_without_friction(system):
    module = rigs.get(system)
    changes, start = CONSERVATIVE[system]
    model = module.build_model(module.Params().replace(**changes))
    model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    x0 = np.concatenate([[start[j] for j in module.joint_names], np.zeros(len(module.joint_names))])
    states = _simulate(model, x0, 10.0)
    n = len(module.joint_names)
    if system != "unam_double_pendulum":  # the end stops would take energy out
        assert np.max(np.abs(states[:, 0])) < 0.9 * model.joint("slider").range[1]
    energies = np.array([_energy(model, x) for x in states[::100]])
    # scale: the largest potential-energy swing, m·g·(height range) of the motion
    scale = np.ptp([_energy(model, np.concatenate([x[:n], np.zeros(n)])) for x in states[::100]])
    assert scale > 0.01  # J: the start really swings (these swing 0.07–0.09 J), not a rest
    assert np.max(np.abs(energies - energies[0])) <= ENERGY_RTOL * scale


# The twin's energy (pendsim.lagrange: Σ q̇·∂L/∂q̇ − L) against MuJoCo's, at random states: the
# same kinetic energy and the same potential up to where each puts its zero (the pivots'
# height against the world's origin), so differences agree. Both are exact expressions of the
# same masses and lengths; the point masses' 1e-12 kg·m² of inertia and rounding leave < 1e-9
# of the states' energy spread.
ENERGY_DIFFERENCE_RTOL = 1e-9


@pytest.mark.parametrize(("system", "params"), ALL_PARAM_CASES)
def test_twin_energy_differences_are_mujocos(system, params):
    module = rigs.get(system)
    model = module.build_model(params)
    model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    analytic = module.analytic_model(params)
    rng = np.random.default_rng(12)
    states = np.array([random_state(module, model, rng) for _ in range(25)])
    mujoco_energy = np.array([_energy(model, x) for x in states])
    twin = analytic.energy(np.array([module.to_report(x) for x in states]))
    assert twin.shape == (25,)
    gap = twin - mujoco_energy  # one constant: the potentials' zeros
    assert np.ptp(gap) <= ENERGY_DIFFERENCE_RTOL * np.ptp(mujoco_energy)
    assert np.ptp(mujoco_energy) > 0.05  # J: the states really differ


def test_non_equilibrium_reports_the_drift():
    module = rigs.get("unam_double_pendulum")
    model = module.build_model()
    x0 = module.from_report([np.radians(10), 0.0, 0.0, 0.0])
    with pytest.raises(NotAnEquilibriumError, match=r"not an equilibrium: max \|drift\| = "):
        linearize(model, x0, [0.0])
    lin = linearize(model, x0, [0.0], allow_drift=True)
    assert not lin.is_equilibrium
    f = module.analytic_model().f(module.to_report(x0), 0.0)
    np.testing.assert_allclose(module.report_map.matrix @ lin.drift, f, rtol=QACC_RTOL)
    # a constant voltage moves the equilibrium too
    with pytest.raises(NotAnEquilibriumError):
        linearize(model, module.from_report([0, 0, 0, 0]), [5.0])


def test_linearize_checks_its_arguments():
    model = rigs.get("cartpole").build_model()
    with pytest.raises(ValueError, match=r"x0 has 3 entries; the model needs 4"):
        linearize(model, [0, 0, 0], [0])
    with pytest.raises(ValueError, match=r"u0 must be finite"):
        linearize(model, None, [np.nan])
    with pytest.raises(ValueError, match=r"dt = 0.0015 s is not a whole number of physics steps"):
        linearize(model, dt=0.0015)
    with pytest.raises(ValueError, match=r"dt must be a positive number of seconds"):
        linearize(model, dt=-0.001)


@pytest.mark.parametrize("system", list(rigs.RIGS))
def test_coordinate_maps_are_inverse_and_absolute(system):
    module = rigs.get(system)
    rng = np.random.default_rng(3)
    for _ in range(10):
        x = rng.normal(size=2 * len(module.joint_names))
        np.testing.assert_allclose(
            module.from_report(module.to_report(x)), x, rtol=1e-14, atol=1e-14
        )
    # where the report's θ2 is absolute, the relative elbow/hinge_2 angle adds to the first
    if "theta2" in module.report_map.state_names:
        n = len(module.joint_names)
        x = np.zeros(2 * n)
        x[n - 2], x[n - 1] = 0.25, 0.5  # first hinge 0.25, relative 0.5
        report = dict(zip(module.report_map.state_names, module.to_report(x), strict=True))
        assert report["theta2"] == pytest.approx(0.75)
    with pytest.raises(ValueError, match=r"state has shape"):
        module.to_report([0.0])

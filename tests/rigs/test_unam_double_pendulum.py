"""``unam_double_pendulum``: its model against the thesis, its analytic twin, its designs."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from controllers.laws import simulate_linear
from pendsim import linearize_rig, rigs
from pendsim.designs import designs_for
from pendsim.mjcf import POINT_MASS_INERTIA
from pendsim.mjstate import StateMap
from pendsim.simulate import Sensing, saturated_samples, simulate
from tests.conftest import rounding_spread

RIG = rigs.get("unam_double_pendulum")
# Products and sums of O(10) numbers in the actuator force: a few ulps.
DRIVE_RTOL = 1e-13
# Kinematic chain of O(1) numbers: a few ulps.
COM_ATOL = 1e-14
# See tests/test_dynamics.py: point-mass inertia and differencing, < 1e-7 relative.
LIN_RTOL = 1e-7
# The free response: 1e-6 rad over 2 s (RK4 at 1 ms errs by ~(ω·h)⁴ per unit time, ω ≈ 8 /s).
FREE_RESPONSE_ATOL = 1e-6
# The thesis's mean absolute estimation errors on its rig, rad.
THESIS_ESTIMATION_ERROR = {"shoulder": 0.0038, "elbow": 0.0034}


def _actuator_torque(model, qvel: float, volts: float) -> float:
    data = mujoco.MjData(model)
    data.joint("shoulder").qvel[0] = qvel
    data.actuator("motor").ctrl[0] = volts
    mujoco.mj_forward(model, data)
    return float(data.joint("shoulder").qfrc_actuator[0])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_torque_law_keeps_ka_and_kb_apart(seed):
    rng = np.random.default_rng(seed)
    p = RIG.Params()
    assert p.ka != p.kb
    model = RIG.build_model(p)
    for _ in range(5):
        v, w = rng.uniform(-24, 24), rng.uniform(-20, 20)
        expected = (p.ka / p.R) * v - (p.ka * p.kb / p.R) * w
        assert _actuator_torque(model, w, v) == pytest.approx(expected, rel=DRIVE_RTOL)
    # MuJoCo's dcmotor would use √(ka·kb) if handed both constants; the model does not
    naive = np.sqrt(p.ka * p.kb) / p.R
    gain = model.actuator("motor").gainprm
    assert gain[1] / gain[0] != pytest.approx(naive)


def test_without_back_emf_the_motor_is_a_pure_gain():
    p = RIG.Params(kb=0.0)
    assert _actuator_torque(RIG.build_model(p), 0.7, 3.0) == pytest.approx(
        3.0 * p.ka / p.R, rel=DRIVE_RTOL
    )


def test_links_are_point_masses():
    p = RIG.Params()
    model = RIG.build_model(p)
    for body, mass in (("link_1", p.m1), ("link_2", p.m2)):
        assert model.body(body).mass[0] == mass
        np.testing.assert_array_equal(model.body(body).inertia, [POINT_MASS_INERTIA] * 3)
    np.testing.assert_allclose(model.body("link_1").ipos, [0, 0, -p.lc1], rtol=1e-15)
    np.testing.assert_allclose(model.body("link_2").ipos, [0, 0, -p.l2], rtol=1e-15)
    assert model.body("link_2").pos[2] == pytest.approx(-p.l1, rel=1e-15)
    moving = model.body_mass[1:].sum()
    assert moving == pytest.approx(p.m1 + p.m2, rel=1e-15)  # visual geoms carry no mass


def test_centres_of_mass_follow_the_thesis_formulas():
    p = RIG.Params()
    model = RIG.build_model(p)
    data = mujoco.MjData(model)
    names = StateMap.of(model)
    shoulder = model.body("link_1").pos
    rng = np.random.default_rng(7)
    s, c = np.sin, np.cos
    for _ in range(20):
        x = np.concatenate([rng.uniform(-np.pi, np.pi, 2), np.zeros(2)])
        names.set(data, x)
        mujoco.mj_kinematics(model, data)
        t1, _, t2, _ = RIG.to_report(x)
        for body, (cx, cz) in {
            "link_1": (p.lc1 * s(t1), -p.lc1 * c(t1)),
            "link_2": (p.l1 * s(t1) + p.l2 * s(t2), -p.l1 * c(t1) - p.l2 * c(t2)),
        }.items():
            xipos = data.body(body).xipos
            np.testing.assert_allclose(
                [xipos[0] - shoulder[0], xipos[2] - shoulder[2]], [cx, cz], atol=COM_ATOL
            )


def test_absolute_damping_moves_b2_onto_the_tendon():
    p = RIG.Params()
    relative = RIG.build_model(p)
    absolute = RIG.build_model(p.replace(damping_convention="absolute"))
    assert relative.dof_damping[relative.joint("elbow").dofadr[0]] == p.b2
    assert relative.tendon_damping[relative.tendon("link2_absolute").id] == 0.0
    assert absolute.dof_damping[absolute.joint("elbow").dofadr[0]] == 0.0
    assert absolute.tendon_damping[absolute.tendon("link2_absolute").id] == p.b2
    assert absolute.dof_damping[absolute.joint("shoulder").dofadr[0]] == p.b1


def test_changed_parameters_reach_the_model():
    p = RIG.Params()
    changed = p.replace(m1=p.m1 * 1.1, g=9.81, encoder_cpr=4096)
    model = RIG.build_model(changed)
    assert model.body("link_1").mass[0] == pytest.approx(p.m1 * 1.1, rel=1e-15)
    np.testing.assert_allclose(model.opt.gravity, [0, 0, -9.81])
    assert model.numeric("shoulder_encoder_resolution").data[0] == pytest.approx(2 * np.pi / 4096)


def test_encoders_count_0_3_degrees():
    for step in RIG.encoder_resolutions(RIG.Params()).values():
        assert step == pytest.approx(np.radians(0.3), rel=1e-12)


def test_the_elbow_encoder_reads_the_relative_angle():
    lin = linearize_rig(RIG)
    # in the thesis's coordinates (θ1, θ̇1, θ2, θ̇2): y = (θ1, θ2 − θ1), no feed-through
    c_report = lin.C @ np.linalg.inv(RIG.report_map.matrix)
    np.testing.assert_allclose(c_report, [[1, 0, 0, 0], [-1, 0, 1, 0]], atol=1e-9)
    np.testing.assert_array_equal(lin.D, np.zeros((2, 1)))


@pytest.mark.parametrize("equilibrium", list(RIG.equilibria))
def test_absolute_convention_matches_its_analytic_model(equilibrium):
    params = RIG.Params(damping_convention="absolute")
    lin = linearize_rig(RIG, at=equilibrium, params=params)
    a_ref, b_ref = RIG.analytic_linearization(lin.x0, 0.0, params)
    scale = np.max(np.abs(a_ref))
    np.testing.assert_allclose(lin.A, a_ref, rtol=LIN_RTOL, atol=LIN_RTOL * scale)
    np.testing.assert_allclose(lin.B, b_ref, rtol=LIN_RTOL, atol=LIN_RTOL * np.max(np.abs(b_ref)))
    # and the two conventions are different systems (b2 acts on another velocity)
    a_rel, _ = RIG.analytic_linearization(lin.x0, 0.0, RIG.Params())
    assert np.max(np.abs(a_rel - a_ref)) > 1e3 * LIN_RTOL * scale


@pytest.mark.parametrize("convention", ["relative", "absolute"])
def test_free_response_matches_solve_ivp(convention):
    params = RIG.Params(damping_convention=convention)
    model = RIG.build_model(params)
    names = StateMap.of(model)
    data = mujoco.MjData(model)
    x0_report = np.array([np.radians(30.0), 0.0, 0.0, 0.0])  # θ1 = 30°, θ2 = 0, at rest, 0 V
    names.set(data, RIG.from_report(x0_report), [0.0])
    mujoco.mj_forward(model, data)
    states = [names.get(data)]
    for _ in range(2000):
        mujoco.mj_step(model, data)
        states.append(names.get(data))
    t = np.arange(len(states)) * model.opt.timestep
    analytic = RIG.analytic_model(params)
    reference = solve_ivp(
        lambda _t, x: analytic.f(x, 0.0),
        (0.0, t[-1]),
        x0_report,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        t_eval=t,
    )
    assert reference.success
    report = np.array(states) @ RIG.report_map.matrix.T
    theta = [0, 2]  # θ1 and θ2 in the thesis's order
    np.testing.assert_allclose(report[:, theta], reference.y.T[:, theta], atol=FREE_RESPONSE_ATOL)
    assert np.ptp(report[:, 0]) > np.radians(30), "it did swing"


def test_designs_put_the_documented_poles():
    designs = designs_for("unam_double_pendulum")
    for name, poles in (
        ("pole_placement", (-5 + 1j, -5 - 1j, -14, -15)),
        ("observer", (-95, -96, -97, -98)),
    ):
        got = list(designs[name].closed_loop_poles)
        for p in poles:  # nearest neighbour
            i = int(np.argmin([abs(g - p) for g in got]))
            assert abs(got.pop(i) - p) < 1e-6 * abs(p)
    dt = RIG.control_period
    # Ackermann's single-input placement is good to rounding; the observer's four z-plane
    # poles lie within 0.01 of each other, and an eigenvalue cluster that tight amplifies
    # rounding by ~1/separation: 1e-6 there.
    for name, poles, tol in (
        ("pole_placement_digital", (-5 + 1j, -5 - 1j, -14, -15), 1e-9),
        ("observer_digital", (-95, -96, -97, -98), 1e-6),
    ):
        got = designs[name].closed_loop_poles
        for z in np.exp(np.array(poles) * dt):
            assert np.min(np.abs(got - z)) < tol


def _start(deviation_deg: float) -> np.ndarray:
    return RIG.from_report([np.pi + np.radians(deviation_deg), 0.0, np.pi, 0.0])


def test_digital_pole_placement_with_observer_balances_from_minus_5_degrees():
    p = RIG.Params()
    law = designs_for("unam_double_pendulum")["pole_placement_digital"].law
    run = simulate(RIG.build_model(), law, _start(-5.0), duration=10.0)
    report = run.states @ RIG.report_map.matrix.T
    settled = run["time"] >= 5.0
    # holds: both links within 1° of upright from 5 s on
    assert np.max(np.abs(report[settled, 0] - np.pi)) < np.radians(1.0)
    assert np.max(np.abs(report[settled, 2] - np.pi)) < np.radians(1.0)
    # The −5° start asks for the whole ±24 V, for the first two samples (10 ms) only; the
    # thesis's rig never saturated, from smaller starts.
    at_limit = saturated_samples(run, p.u_max)
    assert 0 < at_limit.size <= 2
    assert run["time"][at_limit].max() <= 2 * law.dt + 1e-12
    # Estimation error of the measured angles, against what the encoders alone explain: the
    # readings' rounding (white, uniform over a count) through the loop gives mean |e| of
    # σ·√(2/π). The run stays within a factor 2 of that either way; the thesis's rig, with
    # friction and noise the model leaves out, reports about three times more.
    spread = rounding_spread("unam_double_pendulum", law)
    late = run["time"] >= 1.0
    for i, joint in enumerate(RIG.joint_names):
        error = np.mean(np.abs(run[f"{joint}_hat"] - run[joint])[late])
        predicted = spread[i] * np.sqrt(2 / np.pi)
        assert 0.5 * predicted < error < 2 * predicted, (joint, error, predicted)
        assert error < THESIS_ESTIMATION_ERROR[joint]


def test_linear_and_nonlinear_closed_loops_agree_for_small_deviations():
    law = designs_for("unam_double_pendulum")["pole_placement_digital"].law
    deviation = np.radians(-0.5)
    x0 = _start(np.degrees(deviation))
    run = simulate(RIG.build_model(), law, x0, duration=3.0, sensing=Sensing(quantize=False))
    linear = simulate_linear(law, law.design_model(), x0, len(run["time"]))
    # Second-order terms (sin θ ≈ θ − θ³/6, products of rates) are relative size ~|δ| = 0.009;
    # allow 5 %, and check the deviation is not trivially zero.
    gap = np.max(np.abs(run.states - linear))
    assert gap < 0.05 * np.max(np.abs(linear - law.x_op))
    assert np.max(np.abs(linear - law.x_op)) > 0.5 * abs(deviation)


def test_the_motor_cannot_hold_the_arm_level_so_the_swingup_plan_pumps():
    # Stall torque at 24 V against the gravity torque of both links stretched horizontal.
    from pendsim.planning import read_plan

    p = RIG.Params()
    stall = p.ka / p.R * p.u_max
    level = p.g * (p.m1 * p.lc1 + p.m2 * (p.l1 + p.l2))
    assert stall < level  # ≈ 0.11 N·m against ≈ 0.15 N·m
    route = read_plan(RIG, "down_down-up_up")
    rate = route.states[:, len(RIG.joints) + RIG.joint_names.index("shoulder")]
    before = route.time < route.time[np.argmax(np.abs(route.states[:, 0]) > 2.5)]
    reversals = np.count_nonzero(np.diff(np.sign(rate[before][np.abs(rate[before]) > 0.1])))
    assert reversals >= 2  # link 1 swings back and forth before it goes over

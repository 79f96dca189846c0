"""``double_cartpole``: two uniform rods on a cart, the report's frame, and the LQR design."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from pendsim import linearize_rig, rigs
from pendsim.designs import designs_for
from pendsim.mjcf import POINT_MASS_INERTIA
from pendsim.mjstate import StateMap
from pendsim.scenarios import run_scenario
from pendsim.simulate import saturated_samples, simulate
from tests.conftest import quantisation_bound

RIG = rigs.get("double_cartpole")
COM_ATOL = 1e-14  # the kinematic chain of O(1) numbers: a few ulps
BOUND_SLACK = 1.5  # nonlinearity on top of the linear ℓ1 bound (runs sit at 0.1–0.2 of it)


def test_poles_are_uniform_rods():
    p = RIG.Params()
    model = RIG.build_model(p)
    for body, mass, length in (("pole_1", p.m1, p.L1), ("pole_2", p.m2, p.L2)):
        # about the hinge axis (y): m·L²/12 about the centre of mass at L/2
        b = model.body(body)
        assert b.mass[0] == mass
        np.testing.assert_allclose(b.ipos, [0, 0, length / 2], rtol=1e-15)
        # the compiler may diagonalise into another axis order; the moments are what matter
        np.testing.assert_allclose(
            np.sort(b.inertia),
            np.sort([mass * length**2 / 12] * 2 + [POINT_MASS_INERTIA]),
            rtol=1e-12,
        )
    assert model.body_mass[1:].sum() == pytest.approx(p.m0 + p.m1 + p.m2, rel=1e-15)


def test_centres_of_mass_follow_the_reports_formulas():
    p = RIG.Params()
    model = RIG.build_model(p)
    data = mujoco.MjData(model)
    names = StateMap.of(model)
    rail = model.body("cart").pos
    rng = np.random.default_rng(7)
    s, c = np.sin, np.cos
    for _ in range(20):
        x = np.concatenate([[rng.uniform(-0.5, 0.5)], rng.uniform(-np.pi, np.pi, 2), np.zeros(3)])
        names.set(data, x)
        mujoco.mj_kinematics(model, data)
        xc, t1, t2 = RIG.to_report(x)[:3]
        for body, (cx, cz) in {
            "pole_1": (xc + p.L1 / 2 * s(t1), p.L1 / 2 * c(t1)),
            "pole_2": (xc + p.L1 * s(t1) + p.L2 / 2 * s(t2), p.L1 * c(t1) + p.L2 / 2 * c(t2)),
        }.items():
            xipos = data.body(body).xipos
            np.testing.assert_allclose(
                [xipos[0] - rail[0], xipos[2] - rail[2]], [cx, cz], atol=COM_ATOL, err_msg=body
            )


def test_the_middle_encoder_reads_the_relative_angle():
    lin = linearize_rig(RIG)
    # on the report's (x, θ1, θ2, ẋ, θ̇1, θ̇2): y = (x, θ1, θ2 − θ1), no feed-through
    c_report = lin.C @ np.linalg.inv(RIG.report_map.matrix)
    expected = np.zeros((3, 6))
    expected[0, 0], expected[1, 1], expected[2, 1], expected[2, 2] = 1, 1, -1, 1
    np.testing.assert_allclose(c_report, expected, atol=1e-9)
    np.testing.assert_array_equal(lin.D, np.zeros((3, 1)))
    # the force is the input: B's cart-acceleration entry is 1/(total mass) at upright, less
    # what the rods' reaction takes (so it is below 1/m0 and above 1/(m0 + m1 + m2))
    p = RIG.Params()
    b_cart = lin.B[RIG.joint_names.index("slider") + 3, 0]
    assert 1 / (p.m0 + p.m1 + p.m2) < b_cart < 1 / p.m0


@pytest.mark.slow
def test_lqr_with_observer_balances_without_saturating():
    p = RIG.Params()
    law = designs_for("double_cartpole")["lqr"].law
    start = RIG.from_report([0.0, 0.05, 0.05, 0.0, 0.0, 0.0])
    run = simulate(RIG.build_model(), law, start, duration=8.0)
    last = run["time"] >= 6.0
    bound = BOUND_SLACK * quantisation_bound("double_cartpole", law)
    deviation = np.max(np.abs(run.states[last] - law.x_op), axis=0)
    assert np.all(deviation <= bound), (deviation, bound)
    assert np.max(np.abs(run["slider"])) < p.travel / 2
    # a 0.05 rad lean of both poles asks for at most 9 N: the 20 N limit is never reached
    assert saturated_samples(run, p.u_max).size == 0


def test_design_and_plant_can_differ():
    plant = RIG.Params().replace(m2=0.24)  # +20 % on the upper pole
    nominal = run_scenario("double_cartpole", "balance", duration=2.0)
    perturbed = run_scenario("double_cartpole", "balance", duration=2.0, plant_params=plant)
    assert not np.array_equal(nominal.trajectory.data, perturbed.trajectory.data)
    assert np.max(np.abs(perturbed.trajectory["hinge_1"][-100:])) < 0.05  # still held

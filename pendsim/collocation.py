"""The collocation problem behind a plan: the analytic twin as a casadi function, Radau IIA
collocation of degree :data:`DEGREE` with the input held over each interval, the NLP solved by
IPOPT, the solution sampled at the control period, and the stiff re-integration check
(:func:`defect`). :mod:`pendsim.planning` poses the problems and keeps the plans."""

from __future__ import annotations

from typing import Any

import numpy as np

from pendsim.params import RigParams
from pendsim.rig import Rig

DEGREE = 5  # Radau collocation points per interval
TOLERANCE = 1e-9  # IPOPT's tolerance


def casadi_dynamics(rig: Rig, params: RigParams):
    # ẋ = f(x, u) of the analytic twin in the report's coordinates, as a casadi Function
    import casadi as ca
    import sympy as sp

    model = rig.analytic_model(params)
    q_s, qd_s, u_s, p_s, mass, forcing = model.lagrangian.symbolic

    def matrix(rows):
        return ca.vertcat(*[ca.horzcat(*row) for row in rows])

    names = {"ImmutableDenseMatrix": matrix, "MutableDenseMatrix": matrix}
    names |= {"sin": ca.sin, "cos": ca.cos, "sqrt": ca.sqrt, "atan": ca.atan}
    mass_of = sp.lambdify((q_s, p_s), mass, modules=[names])
    force_of = sp.lambdify((q_s, qd_s, u_s, p_s), forcing, modules=[names])
    n = len(q_s)
    order = list(model.order)
    x, u = ca.SX.sym("x", 2 * n), ca.SX.sym("u")
    generalised: list[Any] = [x[order.index(o)] for o in range(2 * n)]
    q, qd = generalised[:n], generalised[n:]
    values = [float(v) for v in model.parameter_values]
    qdd = ca.solve(mass_of(q, values), force_of(q, qd, u, values))
    rate = ca.vertcat(*qd, qdd)
    return ca.Function("f", [x, u], [ca.vertcat(*[rate[o] for o in order])]), model


def radau_matrices(degree: int):
    import casadi as ca

    roots = [0.0, *ca.collocation_points(degree, "radau")]
    derivative = np.zeros((degree + 1, degree + 1))
    end = np.zeros(degree + 1)
    polynomials = []
    for j in range(degree + 1):
        basis = np.poly1d([1.0])
        for r in range(degree + 1):
            if r != j:
                basis *= np.poly1d([1.0, -roots[r]]) / (roots[j] - roots[r])
        polynomials.append(basis)
        end[j] = basis(1.0)
        slope = np.polyder(basis)
        for r in range(degree + 1):
            derivative[j, r] = slope(roots[r])
    return roots, derivative, end, polynomials


def solve(
    dynamics, x0, xg, count, interval, u_max, cart, x_max, guess=None, warm: bool = False
) -> dict:
    import casadi as ca

    n = len(x0)
    _, derivative, end, _ = radau_matrices(DEGREE)
    opti = ca.Opti()
    knots = opti.variable(n, count + 1)
    inner = opti.variable(n, count * DEGREE)  # interval k's points: columns kD … kD+D-1
    u = opti.variable(1, count)
    # The whole collocation as a few matrix products (one mapped call of the dynamics, not one
    # per point): interval k's points stacked as a column of n·D, their slopes
    # x_k·D[0, 1:] + X_k·D[1:, 1:] and end point x_k·e_0 + X_k·e[1:] by Kronecker products.
    stacked = ca.reshape(inner, n * DEGREE, count)

    def spread(matrix: np.ndarray):  # matrix ⊗ I_n, its zeros structural (a sparse Jacobian)
        return ca.sparsify(ca.DM(np.kron(matrix, np.eye(n))))

    slopes = ca.mtimes(spread(derivative[1:, 1:].T), stacked) + ca.mtimes(
        spread(derivative[0, 1:].reshape(DEGREE, 1)), knots[:, :count]
    )
    held = ca.reshape(ca.repmat(u, DEGREE, 1), 1, count * DEGREE)  # u_k at each of its points
    rates = dynamics.map(count * DEGREE)(inner, held)
    opti.subject_to(interval * ca.reshape(rates, n * DEGREE, count) == slopes)
    ends = end[0] * knots[:, :count] + ca.mtimes(spread(end[1:].reshape(1, DEGREE)), stacked)
    opti.subject_to(knots[:, 1:] == ends)
    cost = interval * ca.sumsqr(u)
    opti.minimize(cost)
    opti.subject_to(opti.bounded(-u_max, u, u_max))
    if cart is not None and x_max is not None:
        opti.subject_to(opti.bounded(-x_max, knots[cart, :], x_max))
        opti.subject_to(opti.bounded(-x_max, inner[cart, :], x_max))
    opti.subject_to(knots[:, 0] == x0)
    opti.subject_to(knots[:, count] == xg)
    share = np.linspace(0.0, 1.0, count + 1)
    if guess is None:  # a straight line from start to goal
        start_guess = np.asarray(x0)[:, None] * (1 - share) + np.asarray(xg)[:, None] * share
        opti.set_initial(knots, start_guess)
        opti.set_initial(inner, np.repeat(start_guess[:, :-1], DEGREE, axis=1))
    else:  # an earlier solution, stretched onto this horizon
        old = guess["knots"]
        old_share = np.linspace(0.0, 1.0, old.shape[1])
        stretched = np.array([np.interp(share, old_share, row) for row in old])
        opti.set_initial(knots, stretched)
        old_inner = np.linspace(0.0, 1.0, guess["inner"].shape[1])
        new_inner = np.linspace(0.0, 1.0, count * DEGREE)
        opti.set_initial(
            inner, np.array([np.interp(new_inner, old_inner, r) for r in guess["inner"]])
        )
        old_u = np.linspace(0.0, 1.0, len(guess["u"]))
        opti.set_initial(u, np.interp(np.linspace(0.0, 1.0, count), old_u, guess["u"]))
    opti.solver(
        "ipopt",
        {"print_time": False, "ipopt.sb": "yes"},
        # METIS orders MUMPS's factorisations (pivot order 5): on these banded KKT systems its
        # inertia is found without the repeated regularisation the default ordering falls
        # into (the double cart-pole's first solve: 33 iterations instead of 432)
        {
            "print_level": 0,
            "max_iter": 3000,
            "tol": TOLERANCE,
            "mumps_pivot_order": 5,
            # from a nearby solution: start the barrier small, and the guess inside its bounds
            **(
                {"warm_start_init_point": "yes", "mu_init": 1e-5, "warm_start_bound_push": 1e-9}
                if warm
                else {}
            ),
        },
    )
    solution: Any  # casadi's OptiSol, or on failure its OptiAdvanced (the last iterate)
    try:
        solution = opti.solve()
        ok = True
    except RuntimeError:
        solution, ok = opti.debug, False
    stats = opti.stats()
    g_values = np.asarray(solution.value(opti.g)).ravel()
    lower = np.asarray(solution.value(opti.lbg)).ravel()
    upper = np.asarray(solution.value(opti.ubg)).ravel()
    violation = float(np.max(np.maximum(lower - g_values, g_values - upper), initial=0.0))
    return {
        "ok": ok,
        "status": str(stats["return_status"]),
        "iterations": int(stats["iter_count"]),
        "objective": float(solution.value(cost)),
        "violation": max(violation, 0.0),
        "knots": np.asarray(solution.value(knots)).reshape(n, count + 1),
        "inner": np.asarray(solution.value(inner)).reshape(n, count * DEGREE),
        "u": np.asarray(solution.value(u)).ravel(),
        "goal": np.asarray(xg, dtype=float),
    }


def sample(solved: dict, rig: Rig, per_interval: int, dt: float):
    # states at every control sample from each interval's collocation polynomial; the input
    # held over the interval
    _, _, _, polynomials = radau_matrices(DEGREE)
    knots, inner, u = solved["knots"], solved["inner"], solved["u"]
    count = len(u)
    report_states, inputs = [], []
    for k in range(count):
        points = np.column_stack([knots[:, k], inner[:, k * DEGREE : (k + 1) * DEGREE]])
        for s in range(per_interval):
            tau = s / per_interval
            weights = np.array([p(tau) for p in polynomials])
            report_states.append(points @ weights)
            inputs.append(u[k])
    report_states.append(knots[:, -1])
    inputs.append(0.0)
    states = np.array([rig.from_report(x) for x in report_states])
    times = np.arange(len(states)) * dt
    return times, states, np.array(inputs)


def defect(dynamics, solved: dict, interval: float) -> float:
    """The largest gap, over the intervals, between the next knot and the twin's dynamics
    integrated from this knot with the input held (SUNDIALS' CVODES, stiff BDF, 1e-11; every
    interval at once): how well the collocation resolves the dynamics (report units)."""
    import casadi as ca

    knots, u = solved["knots"], solved["u"]
    x, v = ca.SX.sym("x", knots.shape[0]), ca.SX.sym("u")
    flow = ca.integrator(
        "flow",
        "cvodes",
        {"x": x, "p": v, "ode": dynamics(x, v)},
        0.0,
        interval,
        {"abstol": 1e-11, "reltol": 1e-11, "max_num_steps": 100000},
    )
    ends = flow.map(len(u))(x0=knots[:, :-1], p=np.asarray(u)[None, :])["xf"]
    return float(np.max(np.abs(np.asarray(ends) - knots[:, 1:])))


__all__ = ["DEGREE", "TOLERANCE", "casadi_dynamics", "defect", "radau_matrices", "sample", "solve"]

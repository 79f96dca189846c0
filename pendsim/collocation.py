"""The collocation problem behind a plan: the analytic twin as a casadi function, Radau IIA
collocation of degree :data:`DEGREE` with the input held over each interval, the NLP solved by
IPOPT, the solution sampled at the control period, and the stiff re-integration check
(:func:`defect`). :mod:`pendsim.planning` poses the problems and keeps the plans."""

from __future__ import annotations

import atexit
import functools
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pendsim import problem_cache
from pendsim.params import RigParams
from pendsim.rig import Rig

DEGREE = 5  # Radau collocation points per interval
TOLERANCE = 1e-9  # IPOPT's tolerance
# A twin this small (ẋ in casadi instructions) solves sooner in casadi's virtual machine than
# its problem compiles: the cart-pole's 44 (its plan's last solve: 1.0 s in the machine, 2.1 s
# compiled); the others' 238–342 solve two to three times faster compiled, the compile
# included (the pendubot's plan: 5.0 s against 16.5 s).
COMPILE_ABOVE = 100


@dataclass(frozen=True)
class Family:
    """ẋ = ``function(x, u, p)`` of rig ``name``'s analytic twin with its parameters ``p`` an
    input: one problem built on it serves every parameter set."""

    name: str
    function: Any = field(compare=False, repr=False)


@dataclass(frozen=True)
class Twin:
    """ẋ = ``function(x, u)`` of rig ``name``'s analytic twin for the parameter ``values``, in
    the report's coordinates (callable on numbers or casadi symbols), its parameters folded in
    as numbers; ``family`` the same twin with them an input. Twins of the same rig and values
    are equal, so a problem built for one serves the other."""

    name: str
    values: tuple[float, ...]
    function: Any = field(compare=False, repr=False)
    family: Family = field(compare=False, repr=False)

    def __call__(self, x, u):
        return self.function(x, u)


@functools.cache
def _lambdified(rig: Rig):
    # the twin's mass matrix M(q, p) and forces F(q, q̇, u, p) as functions of casadi symbols
    import casadi as ca
    import sympy as sp

    model = rig.analytic_model()
    q_s, qd_s, u_s, p_s, mass, forcing = model.lagrangian.symbolic

    def matrix(rows):
        return ca.vertcat(*[ca.horzcat(*row) for row in rows])

    names = {"ImmutableDenseMatrix": matrix, "MutableDenseMatrix": matrix}
    names |= {"sin": ca.sin, "cos": ca.cos, "sqrt": ca.sqrt, "atan": ca.atan}
    mass_of = sp.lambdify((q_s, p_s), mass, modules=[names])
    force_of = sp.lambdify((q_s, qd_s, u_s, p_s), forcing, modules=[names])
    return mass_of, force_of, len(q_s), len(p_s), list(model.order)


def _rate(rig: Rig, x, u, values):
    # ẋ in the report's order, for parameter values (numbers or symbols)
    import casadi as ca

    mass_of, force_of, n, _, order = _lambdified(rig)
    generalised: list[Any] = [x[order.index(o)] for o in range(2 * n)]
    q, qd = generalised[:n], generalised[n:]
    qdd = ca.solve(mass_of(q, values), force_of(q, qd, u, values))
    rate = ca.vertcat(*qd, qdd)
    return ca.vertcat(*[rate[o] for o in order])


@functools.cache
def _family(rig: Rig) -> Family:
    import casadi as ca

    _, _, n, count, _ = _lambdified(rig)
    x, u, p = ca.SX.sym("x", 2 * n), ca.SX.sym("u"), ca.SX.sym("p", count)
    rate = _rate(rig, x, u, [p[i] for i in range(count)])
    return Family(name=rig.name, function=ca.Function("f", [x, u, p], [rate]))


def casadi_dynamics(rig: Rig, params: RigParams) -> tuple[Twin, Any]:
    """The analytic twin for ``params`` as a :class:`Twin`, and the analytic model itself."""
    import casadi as ca

    model = rig.analytic_model(params)
    values = [float(v) for v in model.parameter_values]
    _, _, n, _, _ = _lambdified(rig)
    x, u = ca.SX.sym("x", 2 * n), ca.SX.sym("u")
    function = ca.Function("f", [x, u], [_rate(rig, x, u, values)])
    twin = Twin(name=rig.name, values=tuple(values), function=function, family=_family(rig))
    return twin, model


@functools.cache
def compiled_options() -> dict:
    """casadi's options that compile a function (and each derivative asked of it) to machine
    code (C, by the system's compiler, in a directory of this process's own that is removed
    at exit), or none where there is no compiler: the same arithmetic, about ten times faster
    than casadi's virtual machine on the twins' Hessians."""
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        return {}
    directory, owner = tempfile.mkdtemp(prefix="pendsim-jit-"), os.getpid()

    def remove() -> None:  # by the process that made it (a forked child may exit first)
        if os.getpid() == owner:
            shutil.rmtree(directory, ignore_errors=True)

    atexit.register(remove)
    options: dict[str, Any] = {
        "jit": True,
        "compiler": "shell",
        "jit_temp_suffix": True,
        "jit_cleanup": False,  # the directory goes at exit, with what the compiler made
        "jit_options": {
            "compiler": compiler,
            "flags": ["-O1"],
            "directory": directory + os.sep,
            "cleanup": False,
        },
    }
    import casadi as ca

    try:  # a compiler that cannot build casadi's code leaves the virtual machine
        x = ca.SX.sym("x")
        ca.Function("probe", [x], [x * x], options)
    except RuntimeError:
        return {}
    return options


@functools.cache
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


@functools.lru_cache(maxsize=8)
def _problem(source: Twin | Family, n, count, interval, degree, cart, railed, warm, near, compiled):
    # The collocation NLP of one shape on a twin (its numbers folded in) or on a rig's family
    # (its parameters an input), built (and compiled) once and solved for any start, goal,
    # limits, guess and, on a family, parameters: unknowns [knots (n, K+1); points (n, K·D);
    # u (K)], parameters [x0; goal] and a family's. A compiled family problem is kept on disk
    # (:mod:`pendsim.problem_cache`), its whole NLP's functions compiled (a later process
    # loads them in under a tenth of a second, and they run faster than the virtual machine
    # around a compiled point: the pendubot's 3 s plan at 28 ms an iteration against 35-45
    # ms); without the cache only the point is compiled, which builds in about half the time.
    # Returns it and where it came from (:data:`ORIGINS`).
    import casadi as ca

    shape = (n, count, interval, degree, cart, railed, warm, near)
    jit = compiled_options() if compiled else {}
    if not (jit and isinstance(source, Family)) or problem_cache.directory() is None:
        point = _point(source, compiled)  # (the point compiled alone builds sooner)
        return _build(source, point, *shape), "compiled" if jit else "virtual machine"
    compiler = jit["jit_options"]
    name = problem_cache.key(
        ca.CasadiMeta.version(),
        compiler["compiler"],
        compiler["flags"],
        _SOURCE,
        source.function.serialize(),
        *shape,
    )
    options = _options(warm, near)

    def generate(directory: Path) -> Path:  # the NLP's functions as one C file
        solver = _build(source, source.function, *shape)
        code = ca.CodeGenerator("nlp")  # (nlp.c, in the build's own directory)
        code.add(solver.oracle())
        for function in solver.get_function():
            code.add(solver.get_function(function))
        return Path(code.generate(f"{directory}{os.sep}"))

    def load(library: str):
        return ca.nlpsol(SOLVER, "ipopt", library, options)

    solver, loaded = problem_cache.cached(name, generate, load, compiler)
    return solver, "compiled, from the cache" if loaded else "compiled"


ORIGINS = ("virtual machine", "compiled", "compiled, from the cache")  # a problem's, in a plan
_SOURCE = Path(__file__).read_text(encoding="utf-8")  # this module: a cached problem's recipe


def _build(source: Twin | Family, point, n, count, interval, degree, cart, railed, warm, near):
    import casadi as ca

    _, derivative, end, _ = radau_matrices(degree)
    knots, inner = ca.MX.sym("knots", n, count + 1), ca.MX.sym("inner", n, count * degree)
    u = ca.MX.sym("u", 1, count)
    x0, goal = ca.MX.sym("x0", n), ca.MX.sym("goal", n)
    shared = isinstance(source, Family)
    p = ca.MX.sym("p", source.function.size1_in(2) if shared else 0)
    # The whole collocation as a few matrix products (one mapped call of the dynamics, not one
    # per point): interval k's points stacked as a column of n·D, their slopes
    # x_k·D[0, 1:] + X_k·D[1:, 1:] and end point x_k·e_0 + X_k·e[1:] by Kronecker products.
    stacked = ca.reshape(inner, n * degree, count)

    def spread(matrix: np.ndarray):  # matrix ⊗ I_n, its zeros structural (a sparse Jacobian)
        return ca.sparsify(ca.DM(np.kron(matrix, np.eye(n))))

    slopes = ca.mtimes(spread(derivative[1:, 1:].T), stacked) + ca.mtimes(
        spread(derivative[0, 1:].reshape(degree, 1)), knots[:, :count]
    )
    held = ca.reshape(ca.repmat(u, degree, 1), 1, count * degree)  # u_k at each of its points
    mapped = point.map(count * degree)
    rates = mapped(inner, held, p) if shared else mapped(inner, held)  # p to every point
    ends = end[0] * knots[:, :count] + ca.mtimes(spread(end[1:].reshape(1, degree)), stacked)
    rows = [
        ca.vec(interval * ca.reshape(rates, n * degree, count) - slopes),  # = 0
        ca.vec(knots[:, 1:] - ends),  # = 0
        ca.vec(u),  # within ±u_max
        *([knots[cart, :].T, inner[cart, :].T] if railed else []),  # within ±x_max
        knots[:, 0] - x0,  # = 0
        knots[:, count] - goal,  # = 0
    ]
    nlp = {
        "x": ca.vertcat(ca.vec(knots), ca.vec(inner), ca.vec(u)),
        "p": ca.vertcat(x0, goal, p),
        "f": interval * ca.sumsqr(u),
        "g": ca.vertcat(*rows),
    }
    return ca.nlpsol(SOLVER, "ipopt", nlp, _options(warm, near))


SOLVER = "collocation"  # the NLP solver's name


def _options(warm: bool, near: bool) -> dict[str, Any]:
    # IPOPT's options for a problem solved cold or ``warm`` (from a nearby solution; ``near``:
    # off a rail, the barrier started small)
    ipopt: dict[str, Any] = {
        "print_level": 0,
        "sb": "yes",
        "max_iter": 3000,
        "tol": TOLERANCE,
        # METIS orders MUMPS's factorisations (pivot order 5): on these banded KKT systems its
        # inertia is found without the repeated regularisation the default ordering falls
        # into (the double cart-pole's first solve: 33 iterations instead of 432). From a
        # nearby solution, where that does not arise, AMD (0): the same iterations, each
        # factorised sooner (the perturbed pendubots' warm plans in 0.48 s against 0.79 s)
        "mumps_pivot_order": 0 if warm else 5,
    }
    if near:  # from a nearby solution: the barrier started small, the guess barely pushed in
        ipopt |= {"warm_start_init_point": "yes", "mu_init": 1e-5, "warm_start_bound_push": 1e-9}
    return {"print_time": False, "ipopt": ipopt}


@functools.lru_cache(maxsize=8)
def _point(source: Twin | Family, compiled: bool):
    # ẋ at one collocation point, as the NLP maps it over them all: compiled to machine code
    # (where there is a compiler), and with it each derivative IPOPT asks of it, while the NLP
    # around it (matrix products, the map) stays in casadi's virtual machine. Compiling the
    # point and not the whole NLP is the same arithmetic in a file a thirtieth the size: the
    # double cart-pole's 1.5 s plan problem, 0.2 MB of C per function against 7.5 MB for the
    # NLP (its sparsity patterns inlined), built in 2.3 s against 5.5 s, solved as fast. (A
    # problem kept on disk for later processes is compiled whole, once: _problem.)
    jit = compiled_options() if compiled else {}
    return _jitted(source, jit) if jit else source.function


def _jitted(source: Twin | Family, options: dict):
    # the point's function compiled with casadi's ``options``
    import casadi as ca

    inputs = source.function.sx_in()
    return ca.Function(f"{source.name}_rate", inputs, source.function.call(inputs), options)


def solve(
    twin: Twin,
    x0,
    xg,
    count,
    interval,
    u_max,
    cart,
    x_max,
    guess=None,
    warm: bool = False,
    degree: int = DEGREE,
    compiled: bool = True,
    shared: bool = False,
) -> dict:
    """The minimum-effort problem from ``x0`` to ``xg`` over ``count`` intervals of
    ``interval`` s (report coordinates), Radau IIA of ``degree`` on each, solved by IPOPT from
    a straight line or from ``guess`` (an earlier solution, stretched onto this grid and
    degree). ``compiled``: the NLP's functions compiled to machine code where there is a C
    compiler (:func:`compiled_options`) and the twin is larger than :data:`COMPILE_ABOVE`; a
    small problem solves sooner without the compile.
    A problem is built once per process for its twin and shape, whatever the numbers;
    ``shared``: a compiled problem on the rig's :class:`Family`, for any parameters (a warm
    start for a changed rig: round-off differs from the twin's, and a cold solve may take
    another path), kept in the cache of compiled problems (:mod:`pendsim.problem_cache`) for
    later processes. The result's ``problem`` says how this process came by the problem, one
    of :data:`ORIGINS`."""
    n = len(x0)
    railed = cart is not None and x_max is not None
    compiled = compiled and twin.function.n_instructions() > COMPILE_ABOVE
    shared = shared and compiled  # what sharing saves is the compile
    source = twin.family if shared else twin
    # ``warm`` (``guess`` a solution of a nearby problem) starts IPOPT's barrier small, except
    # on a rail: a guess on the rail's bound, barely pushed in and with no multipliers, stalls
    # (six perturbed cart-poles took 37 to 2 523 iterations so; from IPOPT's own start, 20–28)
    near = warm and not railed
    solver, origin = _problem(
        source, n, count, interval, degree, cart, railed, warm, near, compiled
    )
    share = np.linspace(0.0, 1.0, count + 1)
    if guess is None:  # a straight line from start to goal
        knots = np.asarray(x0)[:, None] * (1 - share) + np.asarray(xg)[:, None] * share
        inner = np.repeat(knots[:, :-1], degree, axis=1)
        u = np.zeros(count)
    else:  # an earlier solution, stretched onto this horizon
        old = guess["knots"]
        old_share = np.linspace(0.0, 1.0, old.shape[1])
        knots = np.array([np.interp(share, old_share, row) for row in old])
        old_inner = np.linspace(0.0, 1.0, guess["inner"].shape[1])
        new_inner = np.linspace(0.0, 1.0, count * degree)
        inner = np.array([np.interp(new_inner, old_inner, r) for r in guess["inner"]])
        old_u = np.linspace(0.0, 1.0, len(guess["u"]))
        u = np.interp(np.linspace(0.0, 1.0, count), old_u, guess["u"])
    zeros = np.zeros(n * (degree + 1) * count)
    bound = [np.full(count, u_max)] + (
        [np.full(count + 1, x_max), np.full(count * degree, x_max)] if railed else []
    )
    lower = np.concatenate([zeros, *(-b for b in bound), np.zeros(2 * n)])
    upper = np.concatenate([zeros, *bound, np.zeros(2 * n)])
    start = np.concatenate([knots.ravel(order="F"), inner.ravel(order="F"), u])
    result = solver(
        x0=start,
        p=np.concatenate([x0, xg, twin.values if shared else []]),
        lbg=lower,
        ubg=upper,
    )
    stats = solver.stats()
    g_values = np.asarray(result["g"]).ravel()
    violation = float(np.max(np.maximum(lower - g_values, g_values - upper), initial=0.0))
    w = np.asarray(result["x"]).ravel()
    sizes = np.cumsum([n * (count + 1), n * count * degree])
    return {
        "ok": bool(stats["success"]),
        "status": str(stats["return_status"]),
        "iterations": int(stats["iter_count"]),
        "objective": float(result["f"]),
        "violation": max(violation, 0.0),
        "knots": w[: sizes[0]].reshape(n, count + 1, order="F"),
        "inner": w[sizes[0] : sizes[1]].reshape(n, count * degree, order="F"),
        "u": w[sizes[1] :].copy(),
        "goal": np.asarray(xg, dtype=float),
        "problem": origin,
    }


def sample(solved: dict, rig: Rig, per_interval: int, dt: float):
    # states at every control sample from each interval's collocation polynomial; the input
    # held over the interval
    _, _, _, polynomials = radau_matrices(DEGREE)
    knots, inner, u = solved["knots"], solved["inner"], solved["u"]
    count, n = len(u), knots.shape[0]
    # each sample's weights on its interval's points (the knot, then the inner points)
    weights = np.array([[p(s / per_interval) for p in polynomials] for s in range(per_interval)])
    points = np.concatenate(
        [knots[:, :count, None], inner.reshape(n, count, DEGREE)], axis=2
    )  # (n, count, DEGREE + 1)
    report_states = np.einsum("nkd,sd->ksn", points, weights).reshape(count * per_interval, n)
    report_states = np.vstack([report_states, knots[:, -1]])
    inputs = np.append(np.repeat(u, per_interval), 0.0)
    # the report's coordinates are a linear map of MuJoCo's, one matrix for every sample
    states = np.linalg.solve(rig.report_map.matrix, report_states.T).T
    times = np.arange(len(states)) * dt
    return times, states, inputs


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


__all__ = [
    "DEGREE",
    "ORIGINS",
    "TOLERANCE",
    "casadi_dynamics",
    "defect",
    "radau_matrices",
    "sample",
    "solve",
]

"""Euler–Lagrange models derived once with sympy.physics.mechanics, evaluated with numpy.

A rig writes its kinetic and potential energy (through ``sympy.physics.mechanics`` particles
and rigid bodies placed where the report's centre-of-mass formulas put them), its Rayleigh
dissipation function and its generalised input forces; :func:`derive` forms
``M(q)·q̈ = F(q, q̇, u)`` and lambdifies ``M``, ``F`` and (when first asked for) the exact
Jacobians, so the analytic ``f(x, u)``, ``A`` and ``B`` never touch MuJoCo and never
finite-difference.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import sympy as sp
import sympy.physics.mechanics as me

from controllers.exceptions import InputError


@dataclass(frozen=True)
class LagrangianModel:
    """Numeric ``M(q)·q̈ = F(q, q̇, u)`` in generalised coordinates ``q`` (one input ``u``).

    Every method takes ``p``, the values of :attr:`parameters` in that order.
    """

    coordinates: tuple[str, ...]
    parameters: tuple[str, ...]
    _mass: Callable
    _forcing: Callable
    # (q, q̇, u, parameters, M, F) as sympy symbols and matrices, for other back ends and for
    # the Jacobians below
    symbolic: tuple = field(default=(), repr=False, compare=False)
    # the energy E(q, q̇) as a sympy expression in the same symbols (lambdified when first
    # asked for)
    symbolic_energy: object = field(default=None, repr=False, compare=False)

    # The exact Jacobians are differentiated and lambdified when first asked for: two thirds
    # of a derivation's time (the double cart-pole's 1.4 s of 2.1 s), which a plan, whose
    # derivatives are casadi's, never needs.
    @functools.cached_property
    def _residual_jacobian(self) -> Callable:  # d(F − M·q̈)/d[q; q̇] at fixed q̈, (n, 2n)
        q_s, qd_s, u, p_s, mass, forcing = self.symbolic
        qdd_s = sp.symbols(f"qdd0:{len(q_s)}")
        residual = forcing - mass * sp.Matrix(qdd_s)
        return _lambdify((q_s, qd_s, qdd_s, u, p_s), residual.jacobian([*q_s, *qd_s]))

    @functools.cached_property
    def _input_jacobian(self) -> Callable:  # dF/du, shape (n, 1)
        q_s, qd_s, u, p_s, _, forcing = self.symbolic
        return _lambdify((q_s, qd_s, u, p_s), forcing.jacobian([u]))

    @functools.cached_property
    def _energy(self) -> Callable:
        if self.symbolic_energy is None:
            raise InputError("this model was derived without its energy")
        q_s, qd_s, _, p_s, _, _ = self.symbolic
        return _lambdify((q_s, qd_s, p_s), self.symbolic_energy)

    def energy(self, q: np.ndarray, qd: np.ndarray, p: Sequence[float]) -> np.ndarray:
        """The energy ``E = Σ q̇·∂L/∂q̇ − L`` (the kinetic plus the potential) at ``q``,
        ``qd`` of shape ``(n, ...)``: one value per point, shape ``(...)``."""
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        return np.asarray(self._energy(q, qd, p), dtype=float) + np.zeros(q.shape[1:])

    def qacc(
        self,
        q: np.ndarray,
        qd: np.ndarray,
        u: float,
        p: Sequence[float],
        extra: np.ndarray | None = None,
    ) -> np.ndarray:
        """Generalised accelerations ``q̈``, shape ``(n,)``; ``extra`` generalised forces are
        added to ``F`` (dry friction, which the symbolic model leaves out)."""
        mass = np.asarray(self._mass(q, p), dtype=float)
        forcing = np.asarray(self._forcing(q, qd, u, p), dtype=float).reshape(-1)
        if extra is not None:
            forcing = forcing + extra
        return np.linalg.solve(mass, forcing)

    def jacobians(
        self, q: np.ndarray, qd: np.ndarray, u: float, p: Sequence[float]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q̈, ∂q̈/∂[q; q̇], ∂q̈/∂u)`` with shapes ``(n,)``, ``(n, 2n)``, ``(n, 1)``.

        From ``F − M·q̈ = 0``: ``∂q̈/∂x = M⁻¹·∂(F − M·q̈)/∂x`` with ``q̈`` held.
        """
        qdd = self.qacc(q, qd, u, p)
        mass = np.asarray(self._mass(q, p), dtype=float)
        jac_x = np.asarray(self._residual_jacobian(q, qd, qdd, u, p), dtype=float)
        jac_u = np.asarray(self._input_jacobian(q, qd, u, p), dtype=float).reshape(-1, 1)
        return qdd, np.linalg.solve(mass, jac_x), np.linalg.solve(mass, jac_u)


def derive(
    q: Sequence[sp.Function],
    lagrangian: sp.Expr,
    *,
    rayleigh: sp.Expr,
    input_forces: Sequence[sp.Expr],
    u: sp.Symbol,
    parameters: Sequence[sp.Symbol],
) -> LagrangianModel:
    """Form and lambdify the equations of motion.

    Args:
        q: the generalised coordinates as ``dynamicsymbols``.
        lagrangian: ``T − V`` in ``q`` and their time derivatives.
        rayleigh: the dissipation function ``D(q̇)``; its forces are ``−∂D/∂q̇``.
        input_forces: the generalised force on each coordinate from the input ``u`` (the drive
            law, back-EMF included), one expression per coordinate.
        u: the input symbol.
        parameters: every other symbol appearing, in the order the numeric calls pass them.
    """
    n = len(q)
    if len(input_forces) != n:
        raise ValueError(f"input_forces has {len(input_forces)} entries; q has {n}")
    qd = [qi.diff(me.dynamicsymbols._t) for qi in q]
    method = me.LagrangesMethod(lagrangian, list(q))
    method.form_lagranges_equations()
    dissipation = sp.Matrix([-sp.diff(rayleigh, v) for v in qd])
    forcing = method.forcing + dissipation + sp.Matrix(list(input_forces))

    q_s = sp.symbols(f"q0:{n}")
    qd_s = sp.symbols(f"qd0:{n}")
    # Velocities first, or replacing q(t) would also rewrite d q(t)/dt.
    plain = dict(zip(qd, qd_s, strict=True)) | dict(zip(q, q_s, strict=True))
    mass = me.msubs(method.mass_matrix, plain)
    forcing = me.msubs(forcing, plain)
    # the Hamiltonian of a Lagrangian T − V with T quadratic in q̇: T + V
    energy = me.msubs(sum(v * sp.diff(lagrangian, v) for v in qd) - lagrangian, plain)
    p_s = tuple(parameters)
    return LagrangianModel(
        coordinates=tuple(str(qi.func) for qi in q),
        parameters=tuple(str(s) for s in p_s),
        _mass=_lambdify((q_s, p_s), mass),
        _forcing=_lambdify((q_s, qd_s, u, p_s), forcing),
        symbolic=(q_s, qd_s, u, p_s, mass, forcing),
        symbolic_energy=energy,
    )


def _lambdify(args: tuple, expr: sp.Expr | sp.Matrix) -> Callable:
    return sp.lambdify(args, expr, modules="numpy", cse=True)


@dataclass(frozen=True)
class AnalyticModel:
    """A rig's analytic model in the report's coordinates and state order, continuous time.

    ``x`` has shape ``(n_state,)`` ordered as :attr:`state_names`; ``u`` is the scalar input in
    the rig's unit (volts or newtons).
    """

    state_names: tuple[str, ...]
    input_name: str
    lagrangian: LagrangianModel
    parameter_values: tuple[float, ...]
    order: tuple[int, ...]  # report state i is entry order[i] of [q; q̇]
    # dry (Coulomb) friction on each MuJoCo joint, and the map from the generalised
    # (absolute) velocities to the joints' own
    dry: tuple[float, ...] = ()
    joint_rates: tuple[tuple[float, ...], ...] = ()

    @classmethod
    def bind(
        cls,
        lagrangian: LagrangianModel,
        params: object,
        report_map,
        input_name: str,
        *,
        dry: Sequence[float] = (),
    ):
        """The model with ``params``' values (by the Lagrangian's parameter names) in the
        report's state order of ``report_map``; ``dry``: each joint's Coulomb friction, in
        MuJoCo's joint order."""
        rates = np.linalg.inv(np.asarray(report_map.absolute, dtype=float))
        return cls(
            state_names=report_map.state_names,
            input_name=input_name,
            lagrangian=lagrangian,
            parameter_values=tuple(float(getattr(params, n)) for n in lagrangian.parameters),
            order=report_map.order,
            dry=tuple(float(v) for v in dry),
            joint_rates=tuple(map(tuple, rates.tolist())),
        )

    def dry_forces(self, qd: np.ndarray) -> np.ndarray | None:
        """The generalised forces of dry friction at generalised velocities ``qd``: each
        joint's ``−fc·sign(joint rate)``, carried to the generalised coordinates by virtual
        work. Ideal Coulomb friction: zero at rest, so the twin never sticks (MuJoCo's
        ``frictionloss`` does, below its breakaway); None when there is none."""
        if not any(self.dry):
            return None
        rates = np.asarray(self.joint_rates, dtype=float)
        joint = -np.asarray(self.dry) * np.sign(rates @ qd)
        return rates.T @ joint

    def _split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.asarray(x, dtype=float)
        if x.shape != (len(self.order),):
            raise InputError(f"x has shape {x.shape}; expected ({len(self.order)},)")
        generalised = np.empty_like(x)
        generalised[list(self.order)] = x
        n = len(x) // 2
        return generalised[:n], generalised[n:]

    def energy(self, x: np.ndarray) -> np.ndarray:
        """The energy (kinetic plus potential, J) at report states ``x (..., n_state)``,
        shape ``(...)``: the potential's zero where the rig's own formulas put it (the
        pivots' height), so only differences mean anything."""
        x = np.asarray(x, dtype=float)
        if x.shape[-1:] != (len(self.order),):
            raise InputError(f"x has shape {x.shape}; expected (..., {len(self.order)})")
        generalised = np.moveaxis(x[..., np.argsort(self.order)], -1, 0)
        n = len(self.order) // 2
        return self.lagrangian.energy(generalised[:n], generalised[n:], self.parameter_values)

    def f(self, x: np.ndarray, u: float) -> np.ndarray:
        """``ẋ = f(x, u)``, shape ``(n_state,)``."""
        q, qd = self._split(x)
        qdd = self.lagrangian.qacc(q, qd, float(u), self.parameter_values, self.dry_forces(qd))
        return np.concatenate([qd, qdd])[list(self.order)]

    def linearize(self, x: np.ndarray, u: float) -> tuple[np.ndarray, np.ndarray]:
        """Exact ``(A, B) = (∂f/∂x, ∂f/∂u)`` at ``(x, u)``, shapes ``(n, n)`` and ``(n, 1)``;
        dry friction, whose derivative is zero wherever it is defined, is left out."""
        q, qd = self._split(x)
        n = len(q)
        _, dqdd_dx, dqdd_du = self.lagrangian.jacobians(q, qd, float(u), self.parameter_values)
        a_gen = np.zeros((2 * n, 2 * n))
        a_gen[:n, n:] = np.eye(n)
        a_gen[n:, :] = dqdd_dx
        b_gen = np.zeros((2 * n, 1))
        b_gen[n:, :] = dqdd_du
        idx = list(self.order)
        return a_gen[np.ix_(idx, idx)], b_gen[idx, :]

"""Input checks shared by the design functions: shapes, finiteness, sample period."""

from __future__ import annotations

from typing import overload

import numpy as np

from controllers.exceptions import DimensionError, InputError


def matrix(value: object, name: str) -> np.ndarray:
    """``value`` as a finite 2-D float array (a 1-D one is taken as a column)."""
    array = np.asarray(value, dtype=float)
    if array.ndim == 1:
        array = array.reshape(-1, 1)
    if array.ndim != 2:
        raise DimensionError(f"{name} must be 2-D; got {array.ndim}-D with shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise InputError(f"{name} must be finite")
    return array


def pair(A: object, B: object) -> tuple[np.ndarray, np.ndarray]:
    """Check ``A (n, n)`` and ``B (n, m)``."""
    a, b = matrix(A, "A"), matrix(B, "B")
    n = a.shape[0]
    if a.shape != (n, n):
        raise DimensionError(f"A must be square; got {a.shape[0]}×{a.shape[1]}")
    if b.shape[0] != n:
        raise DimensionError(f"B has {b.shape[0]} rows; A is {n}×{n}")
    return a, b


def state_space(
    A: object, B: object, C: object, D: object | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Check ``A (n, n)``, ``B (n, m)``, ``C (p, n)``, ``D (p, m)``; missing D is zeros."""
    a, b = matrix(A, "A"), matrix(B, "B")
    n = a.shape[0]
    if a.shape != (n, n):
        raise DimensionError(f"A must be square; got {a.shape[0]}×{a.shape[1]}")
    if b.shape[0] != n:
        raise DimensionError(f"B has {b.shape[0]} rows; A is {n}×{n}")
    c = matrix(C, "C")
    if c.shape[1] != n:
        raise DimensionError(f"C has {c.shape[1]} columns; A is {n}×{n}")
    d = np.zeros((c.shape[0], b.shape[1])) if D is None else matrix(D, "D")
    if d.shape != (c.shape[0], b.shape[1]):
        raise DimensionError(
            f"D is {d.shape[0]}×{d.shape[1]}; C and B make it {c.shape[0]}×{b.shape[1]}"
        )
    return a, b, c, d


@overload
def sample_period(dt: float) -> float: ...
@overload
def sample_period(dt: None) -> None: ...
def sample_period(dt: float | None) -> float | None:
    """``None`` (continuous) or a positive finite period in seconds."""
    if dt is None:
        return None
    if not np.isfinite(dt) or dt <= 0:
        raise InputError(f"dt must be None (continuous) or a positive number of seconds; got {dt}")
    return float(dt)


def weights(Q: object, R: object, n: int, m: int, *, names: tuple[str, str] = ("Q", "R")):
    """Check ``Q (n, n)`` symmetric ⪰ 0 and ``R (m, m)`` symmetric ≻ 0; return them."""
    q_name, r_name = names
    q, r = matrix(Q, q_name), matrix(R, r_name)
    if q.shape != (n, n):
        raise DimensionError(f"{q_name} is {q.shape[0]}×{q.shape[1]}; expected {n}×{n}")
    if r.shape != (m, m):
        raise DimensionError(f"{r_name} is {r.shape[0]}×{r.shape[1]}; expected {m}×{m}")
    for name, w in ((q_name, q), (r_name, r)):
        if not np.allclose(w, w.T, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(w).max())):
            raise InputError(f"{name} must be symmetric")
    # eigenvalues of a symmetric matrix are accurate to ~eps·‖W‖
    tol = 1e-12 * max(1.0, np.abs(q).max())
    if np.linalg.eigvalsh(q).min() < -tol:
        raise InputError(
            f"{q_name} must be positive semidefinite; "
            f"smallest eigenvalue {np.linalg.eigvalsh(q).min():.3g}"
        )
    if np.linalg.eigvalsh(r).min() <= 0:
        raise InputError(
            f"{r_name} must be positive definite; "
            f"smallest eigenvalue {np.linalg.eigvalsh(r).min():.3g}"
        )
    return q, r


def poles(values: object, n: int) -> np.ndarray:
    """Check ``n`` finite poles whose complex ones come in conjugate pairs."""
    p = np.atleast_1d(np.asarray(values, dtype=complex))
    if p.ndim != 1 or p.size != n:
        raise DimensionError(f"need {n} poles for a {n}-state system; got {p.size}")
    if not np.all(np.isfinite(p)):
        raise InputError("poles must be finite")
    complex_ones = p[np.abs(p.imag) > 1e-12 * np.maximum(1.0, np.abs(p))]
    for value in complex_ones:
        partners = np.abs(complex_ones - np.conj(value)) <= 1e-9 * max(1.0, abs(value))
        if np.count_nonzero(partners) != np.count_nonzero(
            np.abs(complex_ones - value) <= 1e-9 * max(1.0, abs(value))
        ):
            raise InputError(f"complex poles must come in conjugate pairs; {value} has no partner")
    return p


def shapes(owner: object, expected: dict[str, tuple[int, ...]], signals=None) -> None:
    """Each attribute of ``owner`` named in ``expected`` has that shape, and ``signals`` (where
    given) names ``n`` estimates and ``p`` readings for ``expected["C"] == (p, n)``."""
    for name, shape in expected.items():
        found = np.shape(getattr(owner, name))
        if found != shape:
            raise DimensionError(f"{name} is {found}; expected {shape}")
    if signals is not None:
        p, n = expected["C"]
        if len(signals.estimates) != n or len(signals.outputs) != p:
            raise DimensionError("signals must name every estimated state and every reading")


def whole(value: object, name: str, what: str = "") -> None:
    """``value`` is a whole number ≥ 1 (``what``: of which, as the message says it)."""
    if not isinstance(value, int) or value < 1:
        raise InputError(f"{name} must be a whole number ≥ 1{what}; got {value!r}")


def samples(value: object, name: str) -> None:
    """``value`` is a whole number of samples ≥ 0 (a bool is not one)."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise InputError(f"{name} must be a whole number of samples >= 0; got {value!r}")

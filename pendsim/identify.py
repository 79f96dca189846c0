"""A rig's parameters from its recordings (``pendsim identify``): least squares of the MJCF's
encoder readings, simulated with the recorded input, against the recorded ones.

A recording (:func:`pendsim.recordings.read_recording`, format in
``docs/identification.md``) holds the time,
every encoder reading and the input applied from each sample on. The rig starts at rest at
its first readings; where exactly within their counts is fitted too (a nuisance, reported
as ``Fit.start``). The error model is the encoders': each reading is the joint's position
plus whatever noise the rig adds, rounded to a whole count (an error uniform over one count,
step²/12, when noise dithers it). Residuals are taken in counts, their spread is estimated
from the fit itself, so the intervals hold whatever the noise; they come from the Jacobian at
the optimum, ``(JᵀJ)⁻¹·JᵀΩJ·(JᵀJ)⁻¹`` (White's sandwich, with Newey–West lags where the
residuals are correlated from sample to sample; ``s²·(JᵀJ)⁻¹`` for equal independent ones),
and Student's t. Where two estimates are correlated beyond :data:`CORRELATED` the recording
cannot tell them apart; a parameter that moves no reading is held and reported; either way
the fit says so.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from pendsim import rigs
from pendsim.errors import InputError
from pendsim.params import RigParams
from pendsim.recordings import Recording, simulate_readings
from pendsim.rig import Rig

CORRELATED = 0.95  # |correlation| beyond which two estimates are not told apart
NO_EFFECT = 1e-9  # a parameter moving the readings by less than this share of the largest one's
# The variable a parameter is fitted in: its value over this scale. A documented value sets
# the scale; dry friction, documented as 0, is scaled by what moves it.
DRY_SCALE = {"N": 0.1, "N·m": 1e-3}
STEP = 1e-4  # forward-difference step on each scaled variable
# Residuals whose sample-to-sample correlation exceeds this many standard errors (1/√N) are
# taken as correlated: then the intervals sum the scores' covariances over lags as well.
CORRELATED_RESIDUALS = 3.0
# A fitted residual RMS above this many times the readings' own error (their floor) is more
# than the encoders explain: the model misses something the recording shows.
MISSES = 2.0
ROUNDING = 1 / math.sqrt(12)  # counts RMS: a whole-count rounding, dithered
# Not a parameter of the rig: how long after its readings each recorded input took effect
# (s, within one sample), fitted as a share of the sample period from half of one.
DELAY = "delay"


@dataclass(frozen=True)
class Fit:
    """The estimates of ``names`` with standard errors and 95 % intervals, their correlations,
    what the recording cannot tell apart, and the residuals (counts, RMS per sensor) of the
    nominal and the fitted model.

    ``confounded`` lists the pairs correlated beyond :data:`CORRELATED` with their
    correlation; ``no_effect`` the names that do not move the readings at all;
    ``not_identifiable`` is every name in either. ``residual_lag`` is 0 when the residuals
    are independent from sample to sample, else how many samples apart the intervals take
    them as correlated (:func:`residual_lag`). ``start`` is where the fit puts each joint
    at the first sample (rad or m; the first reading is rounded like any other)."""

    rig: str
    names: tuple[str, ...]
    nominal: dict
    estimate: dict
    std_error: dict
    interval: dict
    correlation: np.ndarray
    confounded: tuple[tuple[str, str, float], ...]
    no_effect: tuple[str, ...]
    not_identifiable: tuple[str, ...]
    residual_rms_nominal: dict
    residual_rms_fitted: dict
    residual_lag: int
    reading_floor: dict
    misses: tuple[str, ...]
    start: dict
    params: RigParams  # the whole fitted parameter set
    samples: int
    evaluations: int
    status: str

    def summary(self) -> dict:
        """The fit as plain data (JSON): what ``pendsim identify`` writes beside the set."""
        return {
            "fitted": list(self.names),
            "nominal": self.nominal,
            "estimate": self.estimate,
            "std_error": {n: _finite(v) for n, v in self.std_error.items()},
            "interval_95": {n: [_finite(a), _finite(b)] for n, (a, b) in self.interval.items()},
            "correlation": np.round(self.correlation, 4).tolist(),
            "not_identifiable": list(self.not_identifiable),
            "residual_rms_counts": {
                "nominal": self.residual_rms_nominal,
                "fitted": self.residual_rms_fitted,
            },
            "residuals_correlated_over_samples": self.residual_lag,
            "reading_floor_counts": self.reading_floor,
            "model_misses": list(self.misses),
            "samples": self.samples,
            "status": self.status,
        }


@lru_cache(maxsize=16)
def fittable(rig: Rig, params: RigParams | None = None) -> tuple[str, ...]:
    """The parameters of ``rig`` a fit may name: the real-valued ones that change its MJCF
    (a drawing-only length still changes it; the fit then finds it moves nothing)."""
    base = rig.Params() if params is None else params
    model = rig.mjcf(base)
    names = []
    for f in dataclasses.fields(base):
        value = getattr(base, f.name)
        if not isinstance(value, float):
            continue
        moved = base.replace(**{f.name: value * 1.1 if value else 1e-3})
        if rig.mjcf(moved) != model:
            names.append(f.name)
    return tuple(names)


def check_names(rig: Rig, names, params: RigParams | None = None) -> tuple[str, ...]:
    """``names`` (stripped, deduplicated) if each is :func:`fittable` or :data:`DELAY`;
    otherwise one line naming those that are not, with what may be fitted."""
    allowed = (*fittable(rig, params), DELAY)
    names = tuple(dict.fromkeys(n.strip() for n in names if n.strip()))
    if not names:
        raise InputError(
            f"--fit needs at least one parameter; expected some of: {', '.join(allowed)}"
        )
    unknown = [n for n in names if n not in allowed]
    if unknown:
        raise InputError(
            f"--fit: {', '.join(unknown)} cannot be fitted on {rig.name}; "
            f"expected some of: {', '.join(allowed)}"
        )
    return names


def _fit_variables(base, names, period: float):
    # the scale each parameter is fitted in, and its lower bound (the delay: a share of the
    # period, from 0)
    fields = {f.name: f for f in dataclasses.fields(base)}
    scales, lower = [], []
    for n in names:
        if n == DELAY:
            scales.append(period)
            lower.append(0.0)
            continue
        value, meta = getattr(base, n), fields[n].metadata
        scales.append(abs(value) if value != 0 else DRY_SCALE.get(meta["unit"], 1.0))
        # a positive one may go down to a thousandth of its value, a nonnegative one to 0
        lower.append(
            {"positive": 1e-3 * scales[-1], "nonnegative": 0.0}.get(meta["check"], -np.inf)
        )
    return np.array(scales), np.array(lower)


def fit(
    rig: str | Rig,
    recording: Recording,
    names,
    *,
    params=None,
    threads: int | None = None,
    max_evaluations: int = 40,
) -> Fit:
    """Least-squares estimates of the parameters ``names`` from ``recording``, the rest at
    ``params`` (default documented)."""
    from scipy.optimize import least_squares
    from scipy.stats import t as student

    rig = rigs.get(rig)
    if recording.rig is not rig:
        raise InputError(f"the recording is of {recording.rig.name}, not {rig.name}")
    base = rig.Params() if params is None else params
    names = check_names(rig, names, base)
    scales, lower = _fit_variables(base, names, rig.control_period)
    steps = np.array([rig.encoder_resolutions(base)[s] for s in rig.sensors])
    measured = recording.matrix()
    k, p = len(names), len(steps)
    evaluations = [0]
    # The variables: the scaled parameters, then where each joint really started, in counts
    # from its first reading (a nuisance: the first reading is rounded like any other).
    scales = np.concatenate([scales, np.ones(p)])
    lower = np.concatenate([lower / scales[:k], np.full(p, -np.inf)])
    upper = np.full(k + p, np.inf)
    delay = names.index(DELAY) if DELAY in names else None
    if delay is not None:
        upper[delay] = 1.0  # at most one sample

    def params_of(theta):
        return base.replace(
            **{n: float(v * s) for n, v, s in zip(names, theta, scales, strict=False) if n != DELAY}
        )

    def residuals_of(batch):
        evaluations[0] += len(batch)
        sim = simulate_readings(
            rig,
            [params_of(t) for t in batch],
            recording,
            offsets=np.array([t[k:] for t in batch]) * steps,
            delays=None if delay is None else np.array([t[delay] * scales[delay] for t in batch]),
            threads=threads,
        )
        return ((sim - measured) / steps).reshape(len(batch), -1)

    def fun(theta):
        return residuals_of([theta])[0]

    # the last Jacobian: the optimiser asks again where the fit started and ended
    known: dict[bytes, np.ndarray] = {}

    def jac(theta):
        key = theta.tobytes()
        if key not in known:
            moved = []
            for j in range(len(theta)):
                up = theta.copy()
                up[j] += STEP
                moved.append(up)
            rows = residuals_of([theta, *moved])
            known.clear()
            known[key] = ((rows[1:] - rows[0]) / STEP).T
        return known[key].copy()

    theta0 = np.concatenate(
        [
            [
                0.0 if n == DELAY else getattr(base, n) / s
                for n, s in zip(names, scales[:k], strict=True)
            ],
            np.zeros(p),
        ]
    )
    # a parameter documented as 0 on its bound (dry friction) starts at its scale, the delay
    # half a sample in: a fit started on a bound would see only the one-sided slope there
    start = np.where((theta0 == 0) & (lower == 0), 1.0, theta0)
    if delay is not None:
        start[delay] = 0.5
    # a parameter that moves no reading is held where it is (the fit would wander along it)
    column = np.sqrt(np.sum(jac(start)[:, :k] ** 2, axis=0))
    dead = column <= NO_EFFECT * max(float(np.max(column)), 1e-300)
    free = np.concatenate([~dead, np.ones(p, dtype=bool)])

    def expand(z: np.ndarray) -> np.ndarray:
        theta = start.copy()
        theta[free] = z
        return theta

    def fun_free(z: np.ndarray) -> np.ndarray:
        return fun(expand(z))

    def jac_free(z: np.ndarray) -> np.ndarray:
        return jac(expand(z))[:, free]

    solution = least_squares(
        fun_free,
        start[free],
        jac=jac_free,
        bounds=(lower[free], upper[free]),
        x_scale=1.0,
        xtol=1e-6,
        ftol=1e-6,
        gtol=1e-6,
        max_nfev=max_evaluations,
    )
    theta = expand(solution.x)
    residual = solution.fun
    jacobian = jac(theta)[:, free]
    dof = max(residual.size - int(free.sum()), 1)
    live = np.flatnonzero(~dead)
    lag = residual_lag(residual, p)
    covariance = np.full((k, k), np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        covariance[np.ix_(live, live)] = _covariance(jacobian, residual, p, dof, lag)[
            : len(live), : len(live)
        ]
        sigma = np.where(dead, np.inf, np.sqrt(np.clip(np.diag(covariance), 0.0, None)))
        correlation = covariance / np.outer(sigma, sigma)
    correlation[~np.isfinite(correlation)] = 0.0
    np.fill_diagonal(correlation, 1.0)
    quantile = float(student.ppf(0.975, dof))
    flagged = {int(i) for i in np.flatnonzero(dead)}
    confounded = []
    for i in range(k):
        for j in range(i + 1, k):
            if abs(correlation[i, j]) > CORRELATED:
                flagged |= {i, j}
                confounded.append((names[i], names[j], float(correlation[i, j])))
    nominal_rms = _rms(residuals_of([theta0])[0], len(steps))
    fitted_rms = _rms(residual, len(steps))
    sensors = rig.sensors
    floor = reading_floor(measured / steps)
    return Fit(
        rig=rig.name,
        names=names,
        nominal={n: 0.0 if n == DELAY else float(getattr(base, n)) for n in names},
        estimate={n: float(v * s) for n, v, s in zip(names, theta, scales, strict=False)},
        std_error={n: float(e * s) for n, e, s in zip(names, sigma, scales, strict=False)},
        interval={
            n: (float((v - quantile * e) * s), float((v + quantile * e) * s))
            for n, v, e, s in zip(names, theta, sigma, scales, strict=False)
        },
        correlation=correlation,
        confounded=tuple(confounded),
        no_effect=tuple(names[i] for i in np.flatnonzero(dead)),
        not_identifiable=tuple(names[i] for i in sorted(flagged)),
        residual_rms_nominal=dict(zip(sensors, nominal_rms, strict=True)),
        residual_rms_fitted=dict(zip(sensors, fitted_rms, strict=True)),
        residual_lag=lag,
        reading_floor=dict(zip(sensors, floor.tolist(), strict=True)),
        misses=tuple(
            s for s, rms, f in zip(sensors, fitted_rms, floor, strict=True) if rms > MISSES * f
        ),
        start=dict(zip(sensors, measured[0] + theta[k:] * steps, strict=True)),
        params=params_of(theta),
        samples=len(recording.time),
        evaluations=evaluations[0],
        status=str(solution.message),
    )


def reading_floor(counts: np.ndarray) -> np.ndarray:
    """Each sensor's own reading error, counts RMS, from its readings alone ``(N, p)`` in
    counts: independent errors of variance σ² give second differences of variance 6σ², and a
    smooth motion adds little at a rig's sample period (its curvature over one period² is a
    small part of a count); never below a dithered count's rounding, 1/√12 (a joint at rest
    reads one count, its second differences zero)."""
    second = np.diff(np.asarray(counts, dtype=float), n=2, axis=0)
    return np.maximum(np.sqrt(np.mean(second**2, axis=0) / 6), ROUNDING)


def residual_lag(residual: np.ndarray, p: int) -> int:
    """How many samples apart residuals are taken as correlated: 0 when each sensor's
    lag-1 autocorrelation is within :data:`CORRELATED_RESIDUALS`/√N of zero (rounding
    dithered by noise, as on a rig whose readings flicker), otherwise the Newey–West rule
    ⌈4·(N/100)^(2/9)⌉ (an undithered count held while a joint creeps or rests)."""
    per = residual.reshape(-1, p)
    n = len(per)
    centred = per - per.mean(axis=0)
    scale = np.sum(centred**2, axis=0)
    rho = np.sum(centred[1:] * centred[:-1], axis=0) / np.where(scale > 0, scale, 1.0)
    if np.max(np.abs(rho)) <= CORRELATED_RESIDUALS / math.sqrt(n):
        return 0
    return math.ceil(4 * (n / 100) ** (2 / 9))


def _covariance(
    jacobian: np.ndarray, residual: np.ndarray, p: int, dof: int, lag: int
) -> np.ndarray:
    # The estimates' covariance from the Jacobian at the optimum: the sandwich H⁻¹·S·H⁻¹
    # with H = JᵀJ and S the per-sample scores' covariance (White's: robust to residuals
    # whose size varies, as a reading's rounding does with its speed), summed over ``lag``
    # samples with Newey–West weights where residuals are correlated; scaled by N/dof.
    # (With equal, independent residuals this is s²·(JᵀJ)⁻¹.)
    k = jacobian.shape[1]
    scores = (jacobian * residual[:, None]).reshape(-1, p, k).sum(axis=1)  # (N, k)
    spread = scores.T @ scores
    for shift in range(1, lag + 1):
        weight = 1.0 - shift / (lag + 1)
        cross = scores[shift:].T @ scores[:-shift]
        spread += weight * (cross + cross.T)
    inverse = np.linalg.pinv(jacobian.T @ jacobian)
    return inverse @ spread @ inverse * (residual.size / dof)


def _finite(value: float) -> float | None:
    # JSON has no infinity: an unbounded interval's end is null
    return float(value) if math.isfinite(value) else None


def _rms(residual: np.ndarray, p: int) -> list[float]:
    per = residual.reshape(-1, p)
    return [float(v) for v in np.sqrt(np.mean(per**2, axis=0))]


__all__ = ["Fit", "check_names", "fit", "fittable", "reading_floor", "residual_lag"]

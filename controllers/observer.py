"""State feedback on an observer's estimate, with optional integral action: the law behind every
balance design. Its sample is affine in its state and readings (:mod:`controllers.affine`),
which is also how it runs, how it exports and how it describes itself as a linear system."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, replace

import numpy as np

from controllers import _validate
from controllers.affine import AffineSample
from controllers.exceptions import DimensionError, InputError
from controllers.laws import (
    LinearController,
    LinearPlant,
    Signals,
    StateFeedback,
    Step,
    batch_size,
    matvec,
)

ESTIMATOR_FORMS = ("predictor", "current")


@dataclass(frozen=True, kw_only=True, eq=False)
class ObserverFeedback:
    """State feedback on an observer's estimate, with optional integral action.

    Plant model (discrete at ``dt``, deviations): ``x⁺ = A·x + B·u``, ``y = C·x``.
    Estimator ``form``:
      * ``"predictor"``: ``x̂[k+1] = A·x̂[k] + B·u[k] + L·(y[k] − C·x̂[k])``, feedback on ``x̂[k]``;
      * ``"current"``: ``x̄ = x̂⁻ + L·(y[k] − C·x̂⁻)`` (``L`` the filter/innovation gain), feedback
        on ``x̄``, then ``x̂⁻[k+1] = A·x̄ + B·u[k]``.
    Integral action (``Ci`` given): ``ξ[k+1] = ξ[k] + dt·(r − Ci·x̂)`` (MATLAB lqi), and
    ``u = u_op − K·[x̂; ξ]``; otherwise ``u = u_op − K·x̂`` (the reference is not used).
    The applied input is clipped to ``±u_max`` and the estimator is fed the clipped value.
    State: ``[x̂ − x_op; ξ]``, shape ``(n + n_int,)`` or ``(N, n + n_int)``.

    ``delay`` (whole samples, default 0): the readings are that old, ``y[k] = C·x[k − d]``.
    The estimator above then runs ``d`` samples behind, on ``x[k − d]``, and the law keeps
    the ``d`` inputs it applied since; the estimate fed back (and integrated) is the present
    one predicted across them, ``x̂[k] = A^d·x̂[k − d] + Σ A^(d−1−i)·B·u[k − d + i]``. State:
    ``[x̂[k − d] − x_op; u[k − d] − u_op, …, u[k − 1] − u_op; ξ]``.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    K: np.ndarray
    L: np.ndarray
    dt: float
    x_op: np.ndarray
    y_op: np.ndarray
    u_op: np.ndarray
    signals: Signals
    u_max: float = np.inf
    form: str = "predictor"
    Ci: np.ndarray | None = None
    delay: int = 0
    _sample: AffineSample = dataclasses.field(init=False, repr=False)

    def __post_init__(self) -> None:
        a, b, c, _ = _validate.state_space(self.A, self.B, self.C)
        _validate.sample_period(self.dt)
        n, m, p = a.shape[0], b.shape[1], c.shape[0]
        n_int = 0 if self.Ci is None else np.atleast_2d(self.Ci).shape[0]
        if np.shape(self.K) != (m, n + n_int):
            raise DimensionError(f"K is {np.shape(self.K)}; expected ({m}, {n + n_int})")
        if np.shape(self.L) != (n, p):
            raise DimensionError(f"L is {np.shape(self.L)}; expected ({n}, {p})")
        if self.form not in ESTIMATOR_FORMS:
            raise InputError(f"form must be one of {', '.join(ESTIMATOR_FORMS)}; got {self.form!r}")
        if not self.u_max > 0:
            raise InputError(f"u_max must be > 0; got {self.u_max}")
        _validate.samples(self.delay, "delay")
        sizes = (len(self.signals.outputs), len(self.signals.inputs), len(self.signals.estimates))
        if sizes != (p, m, n):
            raise DimensionError(
                f"signals name {sizes[0]} outputs, {sizes[1]} inputs and {sizes[2]} estimates; "
                f"C, B and A make it {p}, {m} and {n}"
            )
        object.__setattr__(self, "_sample", self._affine())

    @property
    def n_plant(self) -> int:
        """Length of the plant estimate ``x̂``."""
        return int(np.shape(self.A)[0])

    @property
    def n_estimator(self) -> int:
        """Length of the estimator's state: ``x̂`` and the ``delay`` inputs kept."""
        return self.n_plant + self.delay * int(np.shape(self.B)[1])

    @property
    def n_states(self) -> int:
        """Length of the law's state ``[x̂; kept inputs; ξ]``."""
        return self.n_estimator + (0 if self.Ci is None else np.atleast_2d(self.Ci).shape[0])

    def initial_state(self, batch: int | None = None) -> np.ndarray:
        """Estimate at the operating point, integrator empty."""
        return np.zeros(self.n_states if batch is None else (batch, self.n_states))

    def prediction(self, state: np.ndarray) -> np.ndarray:
        """The estimate held for the next sample (absolute; the present one, with a delay)."""
        estimator = np.asarray(state, dtype=float)[..., : self.n_estimator]
        return estimator @ self._delayed()[3].T + self.x_op

    def seeded_state(self, estimate: np.ndarray) -> np.ndarray:
        """A state predicting ``estimate`` (absolute), integrator empty; NaN rows start fresh."""
        estimate = np.asarray(estimate, dtype=float)
        batch = None if estimate.ndim == 1 else estimate.shape[0]
        state = self.initial_state(batch)
        deviation = estimate - self.x_op
        known = np.all(np.isfinite(deviation), axis=-1, keepdims=True)
        # with a delay, the estimate d samples back that predicts it with no input since
        back = np.linalg.matrix_power(np.asarray(self.A, dtype=float), self.delay)
        deviation = np.linalg.solve(back, np.where(known, deviation, 0.0).T).T
        state[..., : self.n_plant] = deviation
        return state

    def step(self, state: np.ndarray, y: np.ndarray, r: np.ndarray | float = 0.0) -> Step:
        """One sample: ``Step(state⁺, u, x̂)`` with ``x̂`` the absolute estimate fed back."""
        batch = batch_size(y)
        if batch is None:
            one = self._sample.step_floats(
                np.asarray(state, dtype=float).tolist(),
                np.asarray(y, dtype=float).tolist(),
                float(np.asarray(r)),
            )
            return Step(np.array(one[0]), np.array(one[1]), np.array(one[2]))
        reference = np.broadcast_to(np.asarray(r, dtype=float), (batch,))
        return Step(*self._sample.step(state, y, reference))

    # --- the law as a linear system -------------------------------------------------------

    def linear(self) -> ObserverFeedback:
        """This law is linear (with its input clipped)."""
        return self

    def sample(self) -> AffineSample:
        """One sample as an affine map of ``[z; y; r]`` and a clip."""
        return self._sample

    def linear_controller(self) -> LinearController:
        """The law as a linear system from ``[y − y_op; r − Ci·x_op]`` to ``u − u_op``
        (saturation left out), on its own state ``[x̂ − x_op; ξ]``: the sample's matrix."""
        m, nz = len(self.signals.inputs), self.n_states
        matrix = self._sample.matrix
        r_op = float(matvec(np.atleast_2d(self.Ci), self.x_op)[0]) if self.Ci is not None else 0.0
        return LinearController(
            A=matrix[m : m + nz, :nz],
            B=matrix[m : m + nz, nz:],
            C=matrix[:m, :nz],
            D=matrix[:m, nz:],
            dt=self.dt,
            y_op=np.asarray(self.y_op, dtype=float),
            u_op=np.asarray(self.u_op, dtype=float),
            r_op=r_op,
        )

    def design_model(self) -> LinearPlant:
        """The plant model the law was designed on (and its observer runs)."""
        return LinearPlant(
            A=np.asarray(self.A, dtype=float),
            B=np.asarray(self.B, dtype=float),
            C=np.asarray(self.C, dtype=float),
            dt=self.dt,
            x_op=np.asarray(self.x_op, dtype=float),
            y_op=np.asarray(self.y_op, dtype=float),
            u_op=np.asarray(self.u_op, dtype=float),
        )

    def state_feedback(self) -> StateFeedback:
        """``K`` (and ``Ci``) on the true state."""
        ci = None if self.Ci is None else np.atleast_2d(np.asarray(self.Ci, dtype=float))
        return StateFeedback(K=np.atleast_2d(np.asarray(self.K, dtype=float)), Ci=ci, dt=self.dt)

    def estimator(self) -> ObserverFeedback:
        """The same observer with the feedback gain zeroed: the input stays at ``u_op`` while
        the estimate runs (an estimator test on a free plant)."""
        return replace(self, K=np.zeros_like(np.asarray(self.K, dtype=float)))

    def _delayed(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        # The estimator's model on its state [x̂[k − d]; kept inputs] (A, B, C), and the map
        # T onto the present estimate; with no delay, the plant model and T = I.
        a, b, c = (np.asarray(v, dtype=float) for v in (self.A, self.B, self.C))
        n, m, d = self.n_plant, b.shape[1], self.delay
        if d == 0:
            return a, b, c, np.eye(n)
        na = n + m * d
        a_e, b_e = np.zeros((na, na)), np.zeros((na, m))
        a_e[:n, :n], a_e[:n, n : n + m] = a, b  # x̂ advances on the oldest kept input
        a_e[n : na - m, n + m :] = np.eye(m * (d - 1))  # the kept inputs shift down
        b_e[na - m :] = np.eye(m)  # the input applied now is kept last
        powers = [np.linalg.matrix_power(a, i) for i in range(d + 1)]
        t = np.hstack([powers[d], *(powers[d - 1 - i] @ b for i in range(d))])
        return a_e, b_e, np.hstack([c, np.zeros((c.shape[0], m * d))]), t

    def _affine(self) -> AffineSample:
        # One sample as an affine map of v = [z; y; r] (z = [x̂ − x_op; kept inputs; ξ], y and
        # r absolute) onto [u unclipped; z⁺ if u were not clipped; the estimate fed back
        # (absolute)], and the column G that corrects z⁺ for the clipping: z⁺ += G·(u −
        # u_unclipped). The estimator runs on its own state (_delayed); feedback and integral
        # act on the present estimate T·x̂.
        a, b, c, t = self._delayed()
        n = a.shape[0]
        kept = np.zeros((n - self.n_plant, c.shape[0]))  # the kept inputs are known exactly
        l_gain = np.vstack([np.asarray(self.L, dtype=float), kept])
        k = np.atleast_2d(np.asarray(self.K, dtype=float))
        m, p = b.shape[1], c.shape[0]
        ci_x = np.zeros((0, self.n_plant)) if self.Ci is None else np.atleast_2d(self.Ci)
        ci_x = np.asarray(ci_x, dtype=float)
        q = ci_x.shape[0]
        y_op, x_op = np.asarray(self.y_op, float), np.asarray(self.x_op, float)
        u_op = np.asarray(self.u_op, float)
        k_x, k_i, ci = k[:, : self.n_plant] @ t, k[:, self.n_plant :], ci_x @ t
        # the estimate fed back, T·x_u with x_u = P·x̂ + Q·y + q0
        if self.form == "current":
            p_used, q_used, q0 = np.eye(n) - l_gain @ c, l_gain, -l_gain @ y_op
        else:
            p_used, q_used, q0 = np.eye(n), np.zeros((n, p)), np.zeros(n)
        u_z = np.hstack([-k_x @ p_used, -k_i])
        u_y, u_0 = -k_x @ q_used, u_op - k_x @ q0
        if self.form == "current":
            x_z = np.hstack([a @ p_used, np.zeros((n, q))]) + b @ u_z
            x_y, x_0 = a @ q_used + b @ u_y, a @ q0 + b @ (u_0 - u_op)
        else:
            x_z = np.hstack([a - l_gain @ c, np.zeros((n, q))]) + b @ u_z
            x_y, x_0 = b @ u_y + l_gain, b @ (u_0 - u_op) - l_gain @ y_op
        i_z = np.hstack([-self.dt * ci @ p_used, np.eye(q)])
        i_y, i_0 = -self.dt * ci @ q_used, -self.dt * (ci_x @ x_op + ci @ q0)
        e_z = np.hstack([t @ p_used, np.zeros((self.n_plant, q))])
        matrix = np.block(
            [
                [u_z, u_y, np.zeros((m, 1))],
                [x_z, x_y, np.zeros((n, 1))],
                [i_z, i_y, np.full((q, 1), self.dt)],
                [e_z, t @ q_used, np.zeros((self.n_plant, 1))],
            ]
        )
        offset = np.concatenate([u_0, x_0, i_0, t @ q0 + x_op])
        return AffineSample(
            matrix=matrix,
            offset=offset,
            correction=np.vstack([b, np.zeros((q, m))]),
            n_inputs=m,
            n_states=n + q,
            u_max=float(self.u_max),
            name="observer_feedback",
            state_names=self._state_names(),
        )

    def _state_names(self) -> tuple[str, ...]:
        # what each entry of the law's state holds, in order
        d, back = self.delay, f" {self.delay} samples back" if self.delay else ""
        estimates = tuple(f"{e}{back} − x_op" for e in self.signals.estimates)
        kept = tuple(f"{u}[k − {d - i}] − u_op" for i in range(d) for u in self.signals.inputs)
        q = self.n_states - self.n_estimator
        return estimates + kept + tuple(f"integral_{i}" for i in range(q))


__all__ = ["ESTIMATOR_FORMS", "ObserverFeedback"]

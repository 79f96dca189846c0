"""A swing-up that re-plans: nonlinear model-predictive control along a plan, a nonlinear
estimator, and a supervisor that starts the swing again whenever it is lost.

**The predictive controller.** Every ``every`` control samples (one *MPC step*) the law
solves a tracking problem over ``horizon`` MPC steps on a nonlinear model of the rig
(``advance``: the analytic twin, integrated over one MPC step with the input held):

    min  Σ_j (x_j − r_j)ᵀ·Q̄·(x_j − r_j) + R̄·(u_j − v_j)²  +  (x_H − r_H)ᵀ·P·(x_H − r_H)
    s.t. x_{j+1} = F(x_j, u_j),  |u_j| ≤ u_max,  a cart inside ±``bound``,

``r, v`` the plan's states and inputs at the MPC steps ahead, ``Q̄ = every·Q`` and
``R̄ = every·R`` the tracking weights per control sample summed over a step, and ``P`` the
time-varying LQR's cost-to-go at the horizon's end (the goal's Riccati solution once the
horizon reaches past the plan): the terminal cost continues the tracking problem beyond the
horizon, so a short horizon sees the rest of the swing. The solve is a *real-time iteration*
(Gauss–Newton SQP, ``iterations`` per MPC step, one by default): the previous solution
shifted by one step is run on the model from the predicted start in closed loop with the
time-varying LQR of its own linearisation (pre-stabilised shooting: an unstable upright does
not blow the condensed problem up over a long horizon), linearised along the way, condensed to
the feed-forward corrections alone and the resulting dense QP (the inputs' limits and the
rail as linear rows) solved by an active-set solver (DAQP).

**Real time.** A solve uses the readings of the sample it starts at and its inputs take
effect one MPC step later (it starts from the estimate *predicted* that far under the inputs
already committed): the latency, :attr:`PredictiveSwingup.latency`, is one MPC step, whatever
the solve's wall time below it. Between solves the plan's time-varying LQR holds the run on
the solution's predicted states, every control sample.

**The estimator** predicts with the nonlinear model at the control period (``predict``) and
corrects with the plan's Kalman gains (the goal's outside it): right after a kick or a spin.
With readings ``delay`` samples old, the estimate is corrected at the sample they are of and
predicted from there to the present across the inputs applied since (kept in the state).

**The supervisor** (:mod:`controllers.supervisor`) decides, at every MPC step, whether the
run follows the plan, rejoins it elsewhere or is brought to rest to start again: no run ends
spinning at full input.

No MuJoCo here: the model's functions are given (:mod:`pendsim.predictive` builds them from
the analytic twin with casadi).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from controllers import _validate, supervisor
from controllers.angles import whole_turns
from controllers.exceptions import InputError
from controllers.laws import Signals, Step, batch_size, matvec
from controllers.rti import condense, rail_rows, riccati, soft_qp
from controllers.supervisor import (
    ENVELOPE,
    LOST,
    RECOVER,
    REGAIN,
    REJOIN,
    REJOINS,
    REST,
    SWING,
)

# The rail's slack penalties, per metre beyond it and per metre squared. The terminal cost near
# the goal weighs a cart rig's angle at up to ~10⁶ per rad²; a millimetre past the rail must
# cost more than letting the pendulum fall (a fall is recovered, an end stop ends the run).
RAIL_LINEAR, RAIL_QUADRATIC = 1e7, 1e11


class PredictiveState(NamedTuple):
    """A :class:`PredictiveSwingup`'s state (each field with the batch axis first in a batch).

    ``k``: the plan's sample now; ``phase``: samples since the last solve; ``mode``: SWING or
    RECOVER; ``estimate``: the state predicted for this sample; ``offset``: whole turns added
    to the plan; ``sign``: 1 along the plan, −1 along its mirror image;
    ``applied_u``/``applied_x``: the solution being applied (inputs per MPC step, ``(H,)``,
    and its predicted states, ``(H+1, n)``); ``next_u``/``next_x``: the solution that takes
    over at the next MPC step; ``still``: MPC steps spent at rest while recovering;
    ``rejoined``: the times the run has rejoined the plan since it last came to rest or to
    the plan's end, less ``regain`` per MPC step spent recovering;
    ``nominal``: the applied solution's state at this sample (the model run on from its step's
    start at the control period); ``feedback``: the last solve's pre-stabilising gains
    ``(H, n)`` (NaN: none yet); ``kept``: the ``delay`` inputs applied since the sample the
    readings are of, oldest first (``estimate`` is then the state predicted for that one)."""

    k: np.ndarray
    phase: np.ndarray
    mode: np.ndarray
    estimate: np.ndarray
    offset: np.ndarray
    sign: np.ndarray
    applied_u: np.ndarray
    applied_x: np.ndarray
    next_u: np.ndarray
    next_x: np.ndarray
    still: np.ndarray
    rejoined: np.ndarray
    nominal: np.ndarray
    feedback: np.ndarray
    kept: np.ndarray


Linearise = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True, kw_only=True)
class PredictiveSwingup:
    """Nonlinear MPC along a plan with a supervisor (see the module docstring).

    ``states (K+1, n)``, ``inputs (K+1,)``: the plan at every control sample (the last one the
    goal); ``gains (K+1, 1, n)``, ``costs (K+1, n, n)``: its time-varying LQR and cost-to-go;
    ``filters (K+1, n, p)``, ``C (p, n)``: its Kalman gains and the readings' matrix;
    ``rest_cost (n, n)``: the Riccati solution at the start equilibrium (``states[0]``);
    ``Q (n, n)``, ``R``: the tracking weights per control sample. ``linearise(x (H, n),
    u (H,))`` returns the model's linearisation over one MPC step at each point, ``A (H, n,
    n)``, ``B (H, n)``; ``advance(x (n,), u)`` one MPC step of the model with ``u`` held;
    ``closed(x0, feed (H,), gains (H, n), about (H+1, n))`` the model run over the horizon
    with ``u_j = clip(feed_j − gains_j·(x_j − about_j))``, its states ``(H+1, n)`` and
    inputs ``(H,)``; ``predict(x (N, n), u (N,))`` the model's state one control period on.
    ``angles``: the indices of the angle states (whole turns), ``pendulum``: those the
    supervisor watches, ``bound``: ``(index, limit)`` of a cart, or None; ``rejoin``,
    ``envelope`` and ``mirrored``: where a lost run takes the plan up again
    (:mod:`controllers.supervisor`);
    ``delay``: the readings' age in samples (the estimator predicts across it). The QPs are
    solved by DAQP through casadi.
    """

    dt: float
    signals: Signals
    every: int
    horizon: int
    states: np.ndarray
    inputs: np.ndarray
    gains: np.ndarray
    costs: np.ndarray
    filters: np.ndarray
    C: np.ndarray
    rest_cost: np.ndarray
    Q: np.ndarray
    R: float
    u_max: float
    angles: tuple[int, ...]
    pendulum: tuple[int, ...]
    linearise: Linearise = dataclasses.field(repr=False, compare=False)
    closed: Callable[..., tuple[np.ndarray, np.ndarray]] = dataclasses.field(
        repr=False, compare=False
    )
    advance: Callable[[np.ndarray, float], np.ndarray] = dataclasses.field(
        repr=False, compare=False
    )
    predict: Callable[[np.ndarray, np.ndarray], np.ndarray] = dataclasses.field(
        repr=False, compare=False
    )
    bound: tuple[int, float] | None = None
    iterations: int = 1
    arrive_after: int | None = None  # the plan's sample a catch may come from (None: its end)
    lost: float = LOST
    rest: tuple[float, float, float] = REST
    rejoin: float = REJOIN
    rejoins: float = REJOINS  # math.inf: no limit
    regain: float = REGAIN
    envelope: float = ENVELOPE  # math.inf: none
    mirrored: bool = False
    delay: int = 0

    def __post_init__(self) -> None:
        _validate.sample_period(self.dt)
        count, n = np.shape(self.states)
        p = np.shape(self.C)[0]
        expected = {
            "inputs": (count,),
            "gains": (count, 1, n),
            "costs": (count, n, n),
            "filters": (count, n, p),
            "C": (p, n),
            "rest_cost": (n, n),
            "Q": (n, n),
        }
        _validate.shapes(self, expected, self.signals)
        _validate.whole(self.every, "every", " of samples")
        _validate.whole(self.horizon, "horizon", f" of MPC steps ({self.every} periods each)")
        _validate.whole(self.iterations, "iterations")
        _validate.samples(self.delay, "delay")
        if not (np.isfinite(self.regain) and self.regain >= 0):
            raise InputError(f"regain must be a finite share of a rejoin >= 0; got {self.regain}")
        if not self.envelope >= 1:  # (NaN too)
            raise InputError(
                f"envelope must be a multiple >= 1 of the plan's peak rates (inf: none); "
                f"got {self.envelope}"
            )
        if not (np.isfinite(self.u_max) and self.u_max > 0):
            raise InputError(f"u_max must be a finite positive limit; got {self.u_max}")
        if self.bound is not None and not (np.isfinite(self.bound[1]) and self.bound[1] > 0):
            raise InputError(f"bound must be (index, positive limit); got {self.bound}")
        if np.any(np.abs(self.inputs) > self.u_max * (1 + 1e-6)):
            raise InputError(
                f"the plan asks for up to {np.max(np.abs(self.inputs)):g}, beyond ±{self.u_max:g}"
            )

    # --- the contract ---------------------------------------------------------------------

    def linear(self) -> None:
        """A nonlinear, re-planning law: not one linear law."""
        return

    @property
    def latency(self) -> float:
        """Seconds from the readings a solve starts at to its inputs taking effect: one MPC
        step (``every`` control periods)."""
        return self.every * self.dt

    @property
    def samples(self) -> int:
        """Samples in the plan (the last one is the goal)."""
        return int(np.shape(self.states)[0])

    def initial_state(self, batch: int | None = None) -> PredictiveState:
        """At the plan's first sample, the plan itself as the solutions in hand."""
        one = self._fresh(SWING, 0, self.states[0], np.zeros(len(self.states[0])), 1.0)
        return _stack(one, batch)

    def arrived(self, state: PredictiveState) -> np.ndarray:
        """Whether each run has arrived, when a balance law may take it
        (:attr:`controllers.switch.HysteresisSwitch.arrived`): swinging, at or past the plan's
        sample ``arrive_after``, and a cart (where there is one) within ``rest[2]`` m of the
        goal and ``rest[1]`` m/s of rest — a run caught with the cart running at the rail's
        end is lost. The angles are the switch's catch region's to judge. (The cart is judged
        on ``estimate``: with a delay, the state of the readings' sample.)"""
        estimate = np.asarray(state.estimate, dtype=float)
        goal = np.asarray(state.sign)[..., None] * self.states[-1]
        gap = np.abs(estimate - goal - np.asarray(state.offset))
        n = len(self.states[0])
        limits = np.full(n, np.inf)
        if self.bound is not None:
            limits[self.bound[0]] = self.rest[2]
            limits[self.bound[0] + n // 2] = self.rest[1]
        inside = np.all(gap <= limits, axis=-1)
        after = self.samples - 1 if self.arrive_after is None else self.arrive_after
        return (np.asarray(state.mode) == SWING) & (np.asarray(state.k) >= after) & inside

    def prediction(self, state: PredictiveState) -> np.ndarray:
        """The state predicted for the coming sample."""
        estimate = np.asarray(state.estimate, dtype=float)
        if estimate.ndim == 1:
            return self._ahead(estimate[None], np.asarray(state.kept)[None])[0]
        return self._ahead(estimate, np.asarray(state.kept))

    def _ahead(self, x: np.ndarray, kept: np.ndarray) -> np.ndarray:
        # (N, n) states predicted across the (N, delay) inputs kept
        for j in range(self.delay):
            x = self.predict(x, kept[:, j])
        return x

    def seeded_state(self, estimate: np.ndarray) -> PredictiveState:
        """Taking a run over at ``estimate`` (handed back by a balance law): holding the goal
        by the nearest whole turns where every watched angle is within ``lost`` of it, else
        recovering; NaN rows start afresh. With a delay, ``estimate`` is taken as the state
        of the readings' sample, no input kept since (a prediction ``delay`` samples short)."""
        estimate = np.asarray(estimate, dtype=float)
        rows = [estimate] if estimate.ndim == 1 else list(estimate)
        states = []
        for x in rows:
            if not np.all(np.isfinite(x)):
                states.append(self._fresh(SWING, 0, self.states[0], np.zeros(len(x)), 1.0))
                continue
            offset = whole_turns(x, self.states[-1], self.angles)
            near = np.abs(x - self.states[-1] - offset)[list(self.pendulum)]
            if np.all(near <= self.lost):
                states.append(self._fresh(SWING, self.samples - 1, x, offset, 1.0))
            else:
                turns = whole_turns(x, self.states[0], self.angles)
                states.append(self._fresh(RECOVER, 0, x, turns, 1.0))
        if estimate.ndim == 1:
            return states[0]
        return PredictiveState(*(np.stack(f) for f in zip(*states, strict=True)))

    def step(
        self, state: PredictiveState, y: np.ndarray, r: np.ndarray | float = 0.0
    ) -> Step[PredictiveState]:
        """One sample; ``r`` is not used."""
        batch = batch_size(y)
        if batch is None:
            whole = _stack(state, 1)
            out = self.step(whole, np.asarray(y, dtype=float)[None], r)
            return Step(_unstack(out.state), out.u[0], out.estimate[0])
        y = np.asarray(y, dtype=float)
        s = state
        k = np.minimum(s.k, self.samples - 1).astype(int)
        swing = s.mode == SWING
        # correct the prediction: the plan's Kalman gain while swinging (at the sample the
        # readings are of), the goal's otherwise; then predict it to this sample
        behind = np.maximum(k - self.delay, 0)
        gain = np.where(swing[:, None, None], self.filters[behind], self.filters[-1])
        innovation = y - matvec(self.C, s.estimate)
        corrected = s.estimate + matvec(gain, innovation)
        x = self._ahead(corrected, s.kept)
        applied_u, applied_x = s.applied_u.copy(), s.applied_x.copy()
        next_u, next_x = s.next_u.copy(), s.next_x.copy()
        mode, kk, offset, still = s.mode.copy(), s.k.copy(), s.offset.copy(), s.still.copy()
        sign, rejoined, feedback = s.sign.copy(), s.rejoined.copy(), s.feedback.copy()
        for i in np.flatnonzero(s.phase == 0):  # an MPC step begins: solve the one after it
            applied_u[i], applied_x[i] = next_u[i], next_x[i]
            where = (int(mode[i]), float(kk[i]), offset[i], float(sign[i]))
            decided = supervisor.decide(self, *where, int(still[i]), float(rejoined[i]), x[i])
            mode[i], kk[i], offset[i], sign[i], still[i], rejoined[i] = decided
            ahead = self.advance(x[i], float(applied_u[i][0]))
            held = (applied_u[i], applied_x[i], feedback[i])
            where = (int(mode[i]), float(kk[i]), offset[i], float(sign[i]))
            solved = self._plan_next(*where, ahead, *held)
            if solved is None:  # the QP failed: recover, holding what is in hand
                mode[i], offset[i] = RECOVER, whole_turns(x[i], self.states[0], self.angles)
                sign[i] = 1.0  # recovering goes by the plan's own start, as _supervise sets it
                solved = self._plan_next(RECOVER, 0.0, offset[i], 1.0, ahead, *held)
            if solved is None:
                n = len(ahead)
                solved = (
                    np.zeros(self.horizon),
                    np.repeat(ahead[None], self.horizon + 1, 0),
                    np.full((self.horizon, n), np.nan),
                )
            next_u[i], next_x[i], feedback[i] = solved
        # the solution's state at this sample, held on by the plan's LQR
        target = np.where((s.phase == 0)[:, None], applied_x[:, 0], s.nominal)
        # (recovering, the solution alone: the plan's gains are for the plan)
        k_gain = np.where(
            (mode == SWING)[:, None, None],
            self.gains[np.minimum(kk, self.samples - 1).astype(int)],
            0.0,
        )
        u = np.clip(applied_u[:, :1] - matvec(k_gain, x - target), -self.u_max, self.u_max)
        # the estimate for the next readings: one sample on from the sample these are of
        kept = np.concatenate([s.kept, u], axis=1)
        both = self.predict(
            np.concatenate([corrected, target]), np.concatenate([kept[:, 0], applied_u[:, 0]])
        )
        predicted, nominal = both[: len(x)], both[len(x) :]
        advance = np.where(mode == SWING, kk + 1, kk)
        new = PredictiveState(
            k=advance,
            phase=(s.phase + 1) % self.every,
            mode=mode,
            estimate=predicted,
            offset=offset,
            sign=sign,
            applied_u=applied_u,
            applied_x=applied_x,
            next_u=next_u,
            next_x=next_x,
            still=still,
            rejoined=rejoined,
            nominal=nominal,
            feedback=feedback,
            kept=kept[:, 1:],
        )
        return Step(new, u, x)

    def rejoin_at(self, x: np.ndarray) -> tuple[float, np.ndarray, float] | None:
        """Where a lost run at ``x`` takes the plan up (:func:`controllers.supervisor.
        rejoin_at`)."""
        return supervisor.rejoin_at(self, x)

    # --- the solve -------------------------------------------------------------------------

    def _references(self, mode: int, k: float, offset: np.ndarray, sign: float):
        # the reference states (H+1, n) and inputs (H,) from the sample one MPC step ahead,
        # and the terminal cost
        if mode == RECOVER:
            centre = self.states[0] + offset
            return (
                np.repeat(centre[None], self.horizon + 1, 0),
                np.zeros(self.horizon),
                self.rest_cost,
            )
        last = self.samples - 1
        at = np.minimum(int(k) + self.every * (1 + np.arange(self.horizon + 1)), last)
        return sign * self.states[at] + offset, sign * self.inputs[at[:-1]], self.costs[at[-1]]

    def _plan_next(self, mode: int, k: float, offset, sign, start, previous, previous_x, gains):
        # from the solution in hand shifted by one step (its states one step on, its gains)
        reference, inputs, terminal = self._references(mode, k, offset, sign)
        guess = np.concatenate([previous[1:], inputs[-1:]])
        along = np.concatenate([previous_x[1:], reference[-1:]])
        shifted = np.concatenate([gains[1:], gains[-1:]])
        feedback = None if np.isnan(shifted).any() else shifted
        return self._solve(start, reference, inputs, terminal, guess, along, feedback, None)

    def solve(
        self,
        start: np.ndarray,
        reference: np.ndarray,
        reference_inputs: np.ndarray,
        terminal: np.ndarray,
        guess: np.ndarray,
        *,
        along: np.ndarray | None = None,
        iterations: int | None = None,
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """``iterations`` (default the law's) Gauss–Newton SQP iterations of the tracking
        problem from ``start`` along ``reference (H+1, n)``, ``reference_inputs (H,)`` with
        terminal cost ``terminal``, from the inputs ``guess (H,)`` about the states ``along
        (H+1, n)`` (default the reference). Returns the inputs ``(H,)`` and the model's states
        along them ``(H+1, n)``, or None if a QP failed.

        Each iteration is *pre-stabilised*: the model is run from ``start`` in closed loop with
        the time-varying LQR of its own linearisation (the problem's weights) about the
        current trajectory, and the QP's unknowns are the feed-forward corrections
        ``δv`` with ``δu = δv − K·δx``. An unstable upright then cannot blow the condensed
        problem up over a long horizon, as it does in plain single shooting."""
        solved = self._solve(
            start, reference, reference_inputs, terminal, guess, along, None, iterations
        )
        return None if solved is None else solved[:2]

    def _solve(self, start, reference, reference_inputs, terminal, guess, along, gains, iterations):
        # solve(), from the pre-stabilising ``gains`` where given (else along's own); also
        # returns the last gains
        q_bar = self.every * np.asarray(self.Q, dtype=float)
        r_bar = self.every * float(self.R)
        count = self.horizon
        weights = np.repeat(q_bar[None], count + 1, 0)
        weights[-1] = terminal
        feed = np.clip(np.asarray(guess, dtype=float), -self.u_max, self.u_max)
        about = np.asarray(reference if along is None else along, dtype=float)
        if gains is None:
            a, b = self.linearise(about[:-1], feed)
            gains = riccati(a, b, weights, r_bar)
        for _ in range(self.iterations if iterations is None else iterations):
            x, u = self.closed(start, feed, gains, about)
            a, b = self.linearise(x[:-1], u)
            gains = riccati(a, b, weights, r_bar)
            closed = a - b[:, :, None] * gains[:, None, :]
            sx = condense(closed, b)  # (H+1, n, H): dx_j/dv
            su = np.eye(count) - np.einsum("jn,jnh->jh", gains, sx[:-1])  # du_j/dv
            weighted = np.einsum("jnm,jmh->jnh", weights, sx)
            hessian = 2 * (np.einsum("jnh,jng->hg", sx, weighted) + r_bar * su.T @ su)
            gradient = 2 * (
                np.einsum("jnh,jnm,jm->h", sx, weights, x - reference)
                + r_bar * su.T @ (u - reference_inputs)
            )
            rail = rail_rows(x, sx, self.bound)
            penalties = (RAIL_LINEAR, RAIL_QUADRATIC)
            step, ok = soft_qp(hessian, gradient, su, u, self.u_max, *rail, penalties)
            if not ok:
                return None
            feed, about = u + step, x
        x, u = self.closed(start, feed, gains, about)
        return u, x, gains

    def _fresh(
        self, mode: int, k: int, x: np.ndarray, offset: np.ndarray, sign: float
    ) -> PredictiveState:
        # one run's state at plan sample k (SWING) or recovering, the reference as solution
        reference, inputs, _ = self._references(mode, k - self.every, offset, sign)
        return PredictiveState(
            k=np.asarray(float(k)),
            phase=np.asarray(0),
            mode=np.asarray(mode),
            estimate=np.asarray(x, dtype=float),
            offset=np.asarray(offset, dtype=float),
            sign=np.asarray(float(sign)),
            applied_u=inputs.copy(),
            applied_x=reference.copy(),
            next_u=inputs.copy(),
            next_x=reference.copy(),
            still=np.asarray(0),
            rejoined=np.asarray(0.0),
            nominal=reference[0].copy(),
            feedback=np.full((self.horizon, len(x)), np.nan),
            kept=np.zeros(self.delay),
        )


def _stack(state: PredictiveState, batch: int | None) -> PredictiveState:
    if batch is None:
        return state
    return PredictiveState(*(np.repeat(np.asarray(f)[None], batch, 0) for f in state))


def _unstack(state: PredictiveState) -> PredictiveState:
    return PredictiveState(*(np.asarray(f)[0] for f in state))


__all__ = ["RECOVER", "SWING", "PredictiveState", "PredictiveSwingup"]

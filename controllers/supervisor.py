"""The re-planning swing-up's supervisor (:class:`controllers.predictive.PredictiveSwingup`):
what the run does at each MPC step. No MuJoCo here.

``SWING`` follows the plan from its sample ``k``. A run whose pendulum is more than ``lost``
rad from it (the goal, past its end) *rejoins* it at the sample nearest its state in the
tracking weights' norm (each angle by its own whole turns), where one is within ``rejoin`` of
the weights' deviations 1/√Q_ii on every state and within ``lost`` on the watched angles (a
sample farther would be lost again at the next MPC step); where the model is odd under
x → −x, u → −u and start and goal are their own mirror images (``mirrored``), the plan
negated is a plan too (the same gains, costs and Kalman gains), searched as well. A run may
rejoin ``rejoins`` times before it is brought to rest, and regains ``regain`` of a rejoin per
MPC step spent recovering. A run faster on a watched angle's rate than ``envelope`` times
the plan's own peak of it is off the plan as well: lost, and taken up by no sample until it
has slowed (a run rejoined while faster pumps a passive joint up, to a speed the limits
cannot brake). Near no sample, after a failed QP or past ``rejoins``, ``RECOVER``: the
same controller towards the start equilibrium (the nearest whole turns, its Riccati cost as
terminal cost) within the limits, rejoining on the way where it can; at rest (angles within
``rest[0]`` rad, rates within ``rest[1]``, a cart within ``rest[2]`` m) the plan starts
again. No run ends spinning at full input.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from controllers.angles import nearest_sample, whole_turns

SWING, RECOVER = 0, 1
LOST = 1.0  # rad from the plan: the swing is lost
REST = (0.1, 0.5, 0.05)  # at rest: angles (rad), rates (rad/s or m/s), cart (m)
# A lost run rejoins a plan sample within REJOIN of the tracking weights' deviations 1/√Q_ii
# on every state, at most REJOINS times before it is at rest or at the plan's end (a plant
# the plan cannot be followed on otherwise flails at full input); REGAIN (off) gives one more
# per 1/REGAIN MPC steps spent recovering, and flails so: docs/swingups.md.
REJOIN, REJOINS, REGAIN = 12.0, 4, 0.0
# A run faster than ENVELOPE times the plan's peak rate on a watched angle is not following
# it (a cart's speed is not watched: on the double cart-pole that cost 8 of 100 plants).
ENVELOPE = 1.25


class Supervised(Protocol):
    """What the supervisor reads of the law (:class:`controllers.predictive.
    PredictiveSwingup`'s fields of the same names)."""

    @property
    def states(self) -> np.ndarray:
        """The plan, one state per control sample."""
        ...

    @property
    def Q(self) -> np.ndarray:
        """The tracking weights on the state."""
        ...

    @property
    def angles(self) -> tuple[int, ...]:
        """The angle states (whole turns)."""
        ...

    @property
    def pendulum(self) -> tuple[int, ...]:
        """The angles watched."""
        ...

    @property
    def lost(self) -> float:
        """rad from the plan: lost."""
        ...

    @property
    def rest(self) -> tuple[float, float, float]:
        """At rest: angles, rates, a cart."""
        ...

    @property
    def rejoin(self) -> float:
        """The rejoin box, in the weights' deviations."""
        ...

    @property
    def rejoins(self) -> float:
        """The rejoins allowed."""
        ...

    @property
    def regain(self) -> float:
        """Rejoins regained per MPC step recovering."""
        ...

    @property
    def envelope(self) -> float:
        """The speeds followed, in the plan's peak rates."""
        ...

    @property
    def mirrored(self) -> bool:
        """Whether the plan negated is a plan."""
        ...

    @property
    def samples(self) -> int:
        """Samples in the plan."""
        ...


def decide(
    law: Supervised,
    mode: int,
    k: float,
    offset,
    sign: float,
    still: int,
    rejoined: float,
    x: np.ndarray,
) -> tuple:
    """``(mode, k, offset, sign, still, rejoined)`` for the MPC step beginning at ``x``, from
    the run's (the fields of :class:`controllers.predictive.PredictiveState`)."""
    may_rejoin = round(rejoined, 9) <= law.rejoins - 1
    if mode == SWING:
        at = min(int(k), law.samples - 1)
        error = np.abs(x - sign * law.states[at] - offset)[list(law.pendulum)]
        # (a run balanced past the plan's end is held there until it arrives: the cart
        # brought back to the centre before a catch)
        if np.any(error > law.lost) or too_fast(law, x):
            joined = rejoin_at(law, x) if may_rejoin else None
            if joined is not None:
                return SWING, *joined, 0, rejoined + 1
            turns = whole_turns(x, law.states[0], law.angles)
            return RECOVER, 0.0, turns, 1.0, 0, rejoined
        return mode, k, offset, sign, still, 0 if at == law.samples - 1 else rejoined
    joined = rejoin_at(law, x) if may_rejoin else None
    if joined is not None:
        return SWING, *joined, 0, rejoined + 1
    offset = whole_turns(x, law.states[0], law.angles)
    error = np.abs(x - law.states[0] - offset)
    limits = np.full(len(x), law.rest[1])  # rates; positions (a cart); angles
    limits[: len(x) // 2], limits[list(law.angles)] = law.rest[2], law.rest[0]
    still = still + 1 if np.all(error <= limits) else 0
    if still >= 2:  # at rest for two MPC steps: swing again
        return SWING, 0.0, offset, 1.0, 0, 0
    return RECOVER, 0.0, offset, 1.0, still, max(0.0, rejoined - law.regain)


def rejoin_at(law: Supervised, x: np.ndarray) -> tuple[float, np.ndarray, float] | None:
    """Where a lost run at ``x`` takes the plan up (the module docstring): ``(the sample, its
    whole turns, the sign of the plan it is on)``, or None where no sample is near."""
    if law.rejoin <= 0 or too_fast(law, x):
        return None
    signs = (1.0, -1.0) if law.mirrored else (1.0,)
    route = np.concatenate([sign * law.states for sign in signs])
    # each state's deviation weighing one unit of tracking cost per sample, 1/√Q_ii
    diagonal = np.diag(np.asarray(law.Q, dtype=float))
    scales = np.divide(
        1, np.sqrt(np.abs(diagonal)), out=np.full(len(diagonal), np.inf), where=diagonal > 0
    )
    # on the watched angles within ``lost`` too: a sample farther is lost again at once
    bounds = np.full(len(diagonal), np.inf)
    bounds[list(law.pendulum)] = law.lost
    found = nearest_sample(x, route, law.angles, scales, law.rejoin, bounds=bounds)
    if found is None:
        return None
    row, turns = found
    return float(row % law.samples), turns, signs[row // law.samples]


def too_fast(law: Supervised, x: np.ndarray) -> bool:
    """Whether the run at ``x`` is faster on a watched angle's rate than ``envelope`` times
    the plan's peak of that rate (either sign)."""
    rates = [len(x) // 2 + i for i in law.pendulum]
    peaks = np.max(np.abs(np.asarray(law.states)[:, rates]), axis=0)
    return bool(np.any(np.abs(x[rates]) > law.envelope * peaks))


__all__ = [
    "ENVELOPE",
    "LOST",
    "RECOVER",
    "REGAIN",
    "REJOIN",
    "REJOINS",
    "REST",
    "SWING",
    "Supervised",
    "decide",
    "rejoin_at",
    "too_fast",
]

"""Energy pumping for a cart-pendulum: the law that swings the pendulum up from hanging.

The pendulum angle θ is measured from upright. For a point mass m at distance l,
``E = ½·m·l²·θ̇² + m·g·l·(cos θ − 1)`` is zero at rest upright and ``−2·m·g·l`` hanging at rest,
and with the cart accelerating at ``a``, ``dE/dt = −m·l·a·θ̇·cos θ``: the law
``a = −a_max·sign(θ̇)·sign(cos θ)`` can only raise it. (The cart-pole report writes the
potential term with a factor ½, a uniform rod's centre of mass at l/2; the rig's model is a
point mass, so the pumping target here is the point mass's energy. Both vanish upright and
share the same law.)

The push is weakened by ``clip(−E/(2·m·g·l), 0, 1)`` so that it fades as E → 0 and the
pendulum arrives slowly enough for a balance law to catch it within the remaining travel.
The cart is held by a stiff position loop whose target is the square wave
``±travel·sign(θ̇·cos θ)``: at the pendulum's frequency its acceleration is then the report's
``−a_max·sign(θ̇)·sign(cos θ)`` in phase, and the cart stays inside ±``travel`` while
swinging.

:class:`EnergyPump` is a :class:`~controllers.laws.Law` on its own; the swing-up *and catch* is
``HysteresisSwitch(first=pump, second=balance, region=...)`` from :mod:`controllers.laws`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from controllers import _validate
from controllers.angles import wrap_angle
from controllers.exceptions import DimensionError, InputError
from controllers.laws import Signals, Step, batch_size

RATE_DEADBAND = 0.3  # rad/s: slower than this the pump keeps its last direction


@dataclass(frozen=True, kw_only=True)
class CartPendulumPlant:
    """What the pump needs to know of the plant: the point-mass cart-pole and its drive.

    ``M``, ``m`` (kg), ``l`` (m), ``g`` (m/s²); the drive ``F = c_u·u − c_v·ẋ``.
    """

    M: float
    m: float
    l: float
    g: float
    c_u: float
    c_v: float

    def energy(self, theta: np.ndarray | float, theta_dot: np.ndarray | float) -> np.ndarray:
        """Pendulum energy relative to rest upright, J (elementwise)."""
        return 0.5 * self.m * self.l**2 * np.square(theta_dot) + self.m * self.g * self.l * (
            np.cos(theta) - 1.0
        )

    def input_for_acceleration(self, a, theta, theta_dot, x_dot) -> np.ndarray:
        """The input giving cart acceleration ``a`` (from the point-mass equations of motion):
        ``F = (M + m·sin²θ)·a + m·g·sin θ·cos θ − m·l·θ̇²·sin θ``, ``u = (F + c_v·ẋ)/c_u``."""
        s, c = np.sin(theta), np.cos(theta)
        force = (self.M + self.m * s**2) * a + self.m * self.g * s * c
        force = force - self.m * self.l * np.square(theta_dot) * s
        return (force + self.c_v * x_dot) / self.c_u


class PumpState(NamedTuple):
    """The pump's state, one entry (or row) per run.

    ``estimate``: its prediction ``(x, θ, ẋ, θ̇)`` for the next sample, shape ``(4,)``/``(N, 4)``;
    ``direction``: the last push direction ±1; ``primed``: whether a reading has been seen.
    """

    estimate: np.ndarray
    direction: np.ndarray
    primed: np.ndarray


@dataclass(frozen=True, kw_only=True)
class EnergyPump:
    """Swing a cart-pendulum up by energy pumping, from the cart and pendulum encoders.

    ``x_output`` and ``theta_output`` name the two readings it uses among
    ``signals.outputs``; ``signals.estimates`` names its estimate ``(x, θ, ẋ, θ̇)`` (in that
    order), which a model-based tracking observer keeps: each channel predicts with the cart
    acceleration asked last sample and ``θ̈ = (g·sin θ − a·cos θ)/l``, and corrects with gains
    ``2ζω_o·h``, ``ω_o²·h`` (ζ = 0.7, ω_o = ``observer_bandwidth``).
    """

    plant: CartPendulumPlant
    dt: float
    u_max: float
    signals: Signals
    x_output: str
    theta_output: str
    a_max: float = 10.0  # m/s², cart acceleration limit while swinging
    travel: float = 0.045  # m, cart excursion allowed while swinging
    kp_cart: float = 225.0  # 1/s², cart position loop: ω = 15 rad/s, 3× the pendulum's
    kd_cart: float = 21.0  # 1/s, damping ratio 0.7
    energy_margin: float = 0.0  # of 2·m·g·l: stop pumping this far below the top
    observer_bandwidth: float = 60.0  # rad/s

    def __post_init__(self) -> None:
        _validate.sample_period(self.dt)
        for name in ("a_max", "travel", "u_max", "observer_bandwidth"):
            if not getattr(self, name) > 0:
                raise InputError(f"{name} must be > 0; got {getattr(self, name)}")
        for name in (self.x_output, self.theta_output):
            if name not in self.signals.outputs:
                raise InputError(f"{name!r} is not among the outputs {self.signals.outputs}")
        if len(self.signals.estimates) != 4:
            raise DimensionError(
                f"signals.estimates must name (x, θ, ẋ, θ̇); got {self.signals.estimates}"
            )

    def linear(self) -> None:
        """Energy pumping is not a linear law."""
        return

    def initial_state(self, batch: int | None = None) -> PumpState:
        """No reading seen yet; pushing towards +x first."""
        shape = () if batch is None else (batch,)
        return PumpState(np.zeros((*shape, 4)), np.ones(shape), np.zeros(shape, dtype=bool))

    def prediction(self, state: PumpState) -> np.ndarray:
        """The estimate for the next sample; NaN before the first reading."""
        return np.where(np.expand_dims(state.primed, -1), state.estimate, np.nan)

    def seeded_state(self, estimate: np.ndarray) -> PumpState:
        """A state predicting ``estimate``, pushing the way the pendulum moves; NaN rows start
        fresh."""
        estimate = np.asarray(estimate, dtype=float)
        known = np.all(np.isfinite(estimate), axis=-1)
        theta, theta_dot = estimate[..., 1], estimate[..., 3]
        direction = np.sign(theta_dot * np.cos(theta))
        seeded = estimate.copy()
        seeded[..., 1] = wrap_angle(theta)
        return PumpState(
            np.where(known[..., None], seeded, 0.0),
            np.where(known & (direction != 0), direction, 1.0),
            known,
        )

    def step(self, state: PumpState, y: np.ndarray, r: np.ndarray | float = 0.0) -> Step:
        """One sample: correct the estimate with the readings, pump, predict the next sample.
        ``r`` is not used."""
        batch_size(y)
        y = np.asarray(y, dtype=float)
        outputs = self.signals.outputs
        x = y[..., outputs.index(self.x_output)]
        theta = wrap_angle(y[..., outputs.index(self.theta_output)])
        h = self.dt
        gain_1, gain_2 = 1.4 * self.observer_bandwidth * h, self.observer_bandwidth**2 * h
        x_p, th_p, xd_p, thd_p = np.moveaxis(np.asarray(state.estimate, dtype=float), -1, 0)
        error_x, error_th = x - x_p, wrap_angle(theta - th_p)
        primed = np.asarray(state.primed)
        x_c = np.where(primed, x_p + gain_1 * error_x, x)
        th_c = np.where(primed, wrap_angle(th_p + gain_1 * error_th), theta)
        xd_c = np.where(primed, xd_p + gain_2 * error_x, 0.0)
        thd_c = np.where(primed, thd_p + gain_2 * error_th, 0.0)

        a, direction = self._acceleration(x_c, th_c, xd_c, thd_c, np.asarray(state.direction))
        u = np.clip(
            self.plant.input_for_acceleration(a, th_c, thd_c, xd_c), -self.u_max, self.u_max
        )

        g, l = self.plant.g, self.plant.l
        thdd = (g * np.sin(th_c) - a * np.cos(th_c)) / l
        predicted = np.stack(
            [
                x_c + xd_c * h + 0.5 * a * h * h,
                th_c + thd_c * h + 0.5 * thdd * h * h,
                xd_c + a * h,
                thd_c + thdd * h,
            ],
            axis=-1,
        )
        estimate = np.stack([x_c, th_c, xd_c, thd_c], axis=-1)
        new_state = PumpState(predicted, direction, np.ones_like(primed, dtype=bool))
        return Step(new_state, u[..., None], estimate)

    def _acceleration(self, x, theta, xd, thd, last):
        # The cart is held by a stiff position loop (natural frequency above the pendulum's),
        # so its acceleration at the pendulum's frequency ω is −ω²·x: to get the report's
        # a = −a_max·sign(θ̇·cos θ), the cart's *position* is sent to +travel·sign(θ̇·cos θ).
        # The square-wave target keeps the cart inside ±travel by construction.
        e_down = 2 * self.plant.m * self.plant.g * self.plant.l
        shortfall = -self.plant.energy(theta, thd) - self.energy_margin * e_down
        weight = np.clip(shortfall / e_down, 0.0, 1.0)
        # below a small rate (at rest, or at a turning point) keep pushing the way we were
        direction = np.where(np.abs(thd) > RATE_DEADBAND, np.sign(thd * np.cos(theta)), last)
        target = self.travel * weight * direction
        a = self.kp_cart * (target - x) - self.kd_cart * xd
        return np.clip(a, -self.a_max, self.a_max), direction

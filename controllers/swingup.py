"""Energy-pumping swing-up of a cart-pendulum, handing over to a balance law near the top.

The pendulum angle θ is measured from upright. For a point mass m at distance l,
``E = ½·m·l²·θ̇² + m·g·l·(cos θ − 1)`` is zero at rest upright and ``−2·m·g·l`` hanging at rest,
and with the cart accelerating at ``a``, ``dE/dt = −m·l·a·θ̇·cos θ``: the report's law
``a = −a_max·sign(θ̇)·sign(cos θ)`` can only raise it. (The sheet writes the potential term
with a factor ½, a uniform rod's centre of mass at l/2; the rig's model is a point mass, so the
pumping target here is the point mass's energy. Both vanish upright and share the same law.)

The push is weakened by ``clip(−E/(2·m·g·l), 0, 1)`` so that it fades as E → 0 and the
pendulum arrives slowly enough for the balance law to catch it within the remaining travel.
The cart is held by a stiff position loop whose target is the square wave
``±travel·sign(θ̇·cos θ)``: at the pendulum's frequency its acceleration is then the report's
``−a_max·sign(θ̇)·sign(cos θ)`` in phase, and the cart stays inside ±``travel`` while
swinging. Near the top the law hands over to a balance law; the hand-over has hysteresis
(catch inside ``catch_angle``, give up outside ``release_angle``) so it does not chatter at
the boundary.

Everything is a pure step function on arrays, like :mod:`controllers.laws`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controllers import _validate

RATE_DEADBAND = 0.3  # rad/s: slower than this the pump keeps its last direction


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """Angle in (−π, π]."""
    return np.pi - np.mod(np.pi - angle, 2 * np.pi)


@dataclass(frozen=True)
class CartPendulumPlant:
    """What the swing-up needs to know of the plant: the point-mass cart-pole and its drive.

    ``M``, ``m`` (kg), ``l`` (m), ``g`` (m/s²); the drive ``F = c_u·u − c_v·ẋ``.
    """

    M: float
    m: float
    l: float
    g: float
    c_u: float
    c_v: float

    def energy(self, theta: float, theta_dot: float) -> float:
        """Pendulum energy relative to rest upright, J."""
        return 0.5 * self.m * self.l**2 * theta_dot**2 + self.m * self.g * self.l * (
            np.cos(theta) - 1.0
        )

    def input_for_acceleration(self, a: float, theta: float, theta_dot: float, x_dot: float):
        """The input giving cart acceleration ``a`` (from the point-mass equations of motion):
        ``F = (M + m·sin²θ)·a + m·g·sin θ·cos θ − m·l·θ̇²·sin θ``, ``u = (F + c_v·ẋ)/c_u``."""
        s, c = np.sin(theta), np.cos(theta)
        force = (self.M + self.m * s**2) * a + self.m * self.g * s * c
        force -= self.m * self.l * theta_dot**2 * s
        return (force + self.c_v * x_dot) / self.c_u


@dataclass(frozen=True)
class EnergySwingUp:
    """Swing-up then balance, from the cart and pendulum encoders.

    ``balance`` is an :class:`~controllers.laws.ObserverFeedback` about upright (the LQG servo);
    ``x_index``, ``theta_index`` pick the cart and angle from ``y``. The swing-up estimates
    its own ``(x, θ, ẋ, θ̇)`` with a model-based tracking observer (see ``_estimate``).
    State: ``[mode, x̂, θ̂, ẋ̂, θ̇̂, a_prev, push direction, balance state...]`` (mode 0 swing,
    1 balance).
    """

    plant: CartPendulumPlant
    balance: object
    dt: float
    u_max: float
    a_max: float = 10.0  # m/s², cart acceleration limit while swinging
    travel: float = 0.045  # m, cart excursion allowed while swinging
    kp_cart: float = 225.0  # 1/s², cart position loop: ω = 15 rad/s, 3× the pendulum's
    kd_cart: float = 21.0  # 1/s, damping ratio 0.7
    energy_margin: float = 0.0  # of 2·m·g·l: stop pumping this far below the top
    catch_angle: float = 0.2  # rad from upright: hand over to the balance law
    release_angle: float = 0.6  # rad: give the pendulum back to the swing-up
    observer_bandwidth: float = 60.0  # rad/s, the swing-up's own state estimate
    x_index: int = 0
    theta_index: int = 1
    estimate_map: tuple[int, int, int, int] = (0, 1, 2, 3)  # x, θ, ẋ, θ̇ in the balance state

    def __post_init__(self) -> None:
        _validate.sample_period(self.dt)
        if not 0 < self.catch_angle < self.release_angle < np.pi:
            raise ValueError(
                "need 0 < catch_angle < release_angle < π for hysteresis; got "
                f"catch_angle={self.catch_angle}, release_angle={self.release_angle}"
            )
        for name in ("a_max", "travel", "u_max", "observer_bandwidth"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0; got {getattr(self, name)}")

    def initial_state(self) -> np.ndarray:
        """Swinging, no estimate yet."""
        start = [0.0, np.nan, 0.0, 0.0, 0.0, 0.0, 1.0]
        return np.concatenate([start, self.balance.initial_state()])

    def _estimate(self, est: np.ndarray, x: float, theta: float) -> np.ndarray:
        # Model-based tracking observer on each channel: predict with the cart acceleration
        # asked last sample and the pendulum's θ̈ = (g·sin θ − a·cos θ)/l, correct with the
        # encoders (gains 2ζω_o, ω_o²: ζ = 0.7, ω_o = observer_bandwidth).
        x_hat, th_hat, xd_hat, thd_hat, a = est
        if np.isnan(x_hat):
            return np.array([x, theta, 0.0, 0.0, 0.0])
        h, g, l = self.dt, self.plant.g, self.plant.l
        thdd = (g * np.sin(th_hat) - a * np.cos(th_hat)) / l
        x_hat, xd_hat = x_hat + xd_hat * h + 0.5 * a * h * h, xd_hat + a * h
        th_hat, thd_hat = th_hat + thd_hat * h + 0.5 * thdd * h * h, thd_hat + thdd * h
        l1, l2 = 1.4 * self.observer_bandwidth, self.observer_bandwidth**2
        ex, eth = x - x_hat, float(wrap_angle(theta - th_hat))
        return np.array(
            [
                x_hat + l1 * h * ex,
                float(wrap_angle(th_hat + l1 * h * eth)),
                xd_hat + l2 * h * ex,
                thd_hat + l2 * h * eth,
                a,
            ]
        )

    def step(self, state: np.ndarray, y: np.ndarray, r: np.ndarray | float = 0.0):
        """One sample: ``(state⁺, u, x̂)``; ``x̂`` is the balance law's estimate while balancing."""
        mode, direction = state[0], state[6]
        inner = state[7:]
        x, theta = float(y[self.x_index]), float(wrap_angle(y[self.theta_index]))
        est = self._estimate(state[1:6], x, theta)
        x_e, th_e, xd, thd = est[:4]
        if mode == 0 and abs(theta) < self.catch_angle:  # switch on the reading itself
            mode = 1.0
            inner = self._handover(x_e, th_e, xd, thd)
        elif mode == 1 and abs(theta) > self.release_angle:
            mode = 0.0
        if mode == 1:
            y_balance = np.array(y, dtype=float)
            y_balance[self.theta_index] = theta
            inner, u, x_hat = self.balance.step(inner, y_balance, r)
            est[4] = 0.0  # the balance law's acceleration is not known here; predict none
        else:
            a, direction = self._pump_acceleration(x_e, th_e, xd, thd, direction)
            u, x_hat = self.plant.input_for_acceleration(a, th_e, thd, xd), None
            est[4] = a
        u = np.clip(np.atleast_1d(u), -self.u_max, self.u_max)
        return np.concatenate([[mode], est, [direction], inner]), u, x_hat

    def _pump_acceleration(self, x, theta, xd, thd, last: float) -> tuple[float, float]:
        # The cart is held by a stiff position loop (natural frequency above the pendulum's),
        # so its acceleration at the pendulum's frequency ω is −ω²·x: to get the report's
        # a = −a_max·sign(θ̇·cos θ), the cart's *position* is sent to +travel·sign(θ̇·cos θ).
        # The square-wave target keeps the cart inside ±travel by construction.
        e_down = 2 * self.plant.m * self.plant.g * self.plant.l
        shortfall = -self.plant.energy(theta, thd) - self.energy_margin * e_down
        weight = np.clip(shortfall / e_down, 0.0, 1.0)
        # below a small rate (at rest, or at a turning point) keep pushing the way we were
        direction = np.sign(thd * np.cos(theta)) if abs(thd) > RATE_DEADBAND else last
        target = self.travel * weight * direction
        a = self.kp_cart * (target - x) - self.kd_cart * xd
        return float(np.clip(a, -self.a_max, self.a_max)), float(direction)

    def _handover(self, x: float, theta: float, xd: float, thd: float) -> np.ndarray:
        # Start the balance law's estimate from what the swing-up knows; integrator empty.
        estimate = np.array(self.balance.x_op, dtype=float)
        for index, value in zip(self.estimate_map, (x, theta, xd, thd), strict=True):
            estimate[index] = value
        return self.balance.seeded_state(estimate)

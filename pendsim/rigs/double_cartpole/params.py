"""The double cart-pole's parameter set: the report's values, and pendsim's choices where it
gives none (see docs/rigs.md#double_cartpole)."""

from __future__ import annotations

from dataclasses import dataclass

from pendsim.params import RigParams, param


@dataclass(frozen=True)
class Params(RigParams):
    """The report's values and pendsim's choices where it gives none."""

    m0: float = param(1.0, "kg", "cart mass")
    m1: float = param(0.4, "kg", "lower pole, uniform rod")
    m2: float = param(0.2, "kg", "upper pole, uniform rod")
    L1: float = param(0.2, "m", "lower pole length")
    L2: float = param(0.4, "m", "upper pole length")
    g: float = param(9.8, "m/s²", "gravity", check="nonnegative")
    fc_cart: float = param(0.0, "N", "dry (Coulomb) friction, cart on rail", check="nonnegative")
    fc1: float = param(0.0, "N·m", "dry (Coulomb) friction, lower hinge", check="nonnegative")
    fc2: float = param(0.0, "N·m", "dry (Coulomb) friction, upper hinge", check="nonnegative")
    u_max: float = param(20.0, "N", "force limit (pendsim's choice: a bench belt drive)")
    travel: float = param(2.0, "m", "rail travel between the end stops (pendsim's choice)")
    encoder_ppr: int = param(1024, "pulses/rev", "hinge encoders (pendsim's choice)", check="count")
    quadrature: int = param(4, "counts/pulse", "hinge encoder decoding", check="count")
    cart_encoder_resolution: float = param(1e-4, "m", "linear scale step (pendsim's choice)")

"""The cart-pole's parameter set: the Arduino report's values (see docs/rigs.md#cartpole)."""

from __future__ import annotations

from dataclasses import dataclass

from pendsim.params import RigParams, param


@dataclass(frozen=True)
class Params(RigParams):
    """The cart-pole's documented values."""

    M: float = param(0.1, "kg", "cart mass")
    m: float = param(0.5, "kg", "pendulum point mass at the tip")
    l: float = param(0.4, "m", "pivot to point mass")
    g: float = param(9.81, "m/s²", "gravity", check="nonnegative")
    Kp: float = param(0.0494, "N·m/A", "motor torque constant")
    Kb: float = param(0.0308, "V·s/rad", "motor back-EMF constant", check="nonnegative")
    R: float = param(6.84, "Ω", "armature resistance")
    L: float = param(0.0105, "H", "armature inductance (neglected in the model)")
    r: float = param(0.005, "m", "belt pulley radius")
    J: float = param(1.5e-5, "kg·m²", "inertia seen by the motor, the report's (M+m)·r²")
    B: float = param(
        3e-4, "N·m·s/rad", "viscous friction fitted by the report", check="nonnegative"
    )
    fc_cart: float = param(
        0.0, "N", "dry (Coulomb) friction, carriage on rail", check="nonnegative"
    )
    fc_pivot: float = param(0.0, "N·m", "dry (Coulomb) friction, pivot", check="nonnegative")
    u_max: float = param(12.0, "V", "supply voltage, the input limit")
    travel: float = param(0.32, "m", "rail travel between the end stops")
    pivot_encoder_ppr: int = param(600, "pulses/rev", "pivot encoder", check="count")
    cart_encoder_pulses: int = param(
        1850, "pulses", "linear encoder over the travel", check="count"
    )
    quadrature: int = param(4, "counts/pulse", "decoding, both channels and edges", check="count")

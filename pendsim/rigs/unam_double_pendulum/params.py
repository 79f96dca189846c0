"""The UNAM pendulum's parameter set: the thesis's values (see
docs/rigs.md#unam_double_pendulum)."""

from __future__ import annotations

from dataclasses import dataclass

from pendsim.params import RigParams, param

DAMPING_CONVENTIONS = ("relative", "absolute")


@dataclass(frozen=True)
class Params(RigParams):
    """The thesis's documented values."""

    m1: float = param(0.065, "kg", "link 1 mass")
    l1: float = param(0.15, "m", "shoulder to elbow")
    lc1: float = param(0.113, "m", "shoulder to link-1 centre of mass")
    m2: float = param(0.025, "kg", "link 2 mass")
    l2: float = param(0.173, "m", "elbow to link-2 centre of mass")
    l2T: float = param(0.235, "m", "overall length of link 2 (drawing only)")
    b1: float = param(0.002, "N·m·s/rad", "viscous friction, link 1", check="nonnegative")
    b2: float = param(0.0002, "N·m·s/rad", "viscous friction, link 2", check="nonnegative")
    fc1: float = param(0.0, "N·m", "dry (Coulomb) friction, shoulder", check="nonnegative")
    fc2: float = param(0.0, "N·m", "dry (Coulomb) friction, elbow", check="nonnegative")
    g: float = param(9.78, "m/s²", "gravity", check="nonnegative")
    ka: float = param(0.07467, "N·m/A", "motor torque constant")
    kb: float = param(0.0567, "V·s/rad", "motor back-EMF constant", check="nonnegative")
    R: float = param(15.917, "Ω", "motor resistance")
    u_max: float = param(24.0, "V", "rated voltage and power-stage limit, the input limit")
    I_stall: float = param(1.5, "A", "locked-rotor current at rated voltage (not in the model)")
    encoder_cpr: int = param(1200, "counts/rev", "both encoders (0.3°)", check="count")
    damping_convention: str = param(
        "relative",
        "",
        "where b2 acts: relative (joint) or absolute (thesis)",
        check=DAMPING_CONVENTIONS,
    )

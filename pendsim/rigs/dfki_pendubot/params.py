"""DFKI's pendubot's parameter set: their design C.1, model 1.0 as the RealAIGym leaderboard
simulates it (see docs/rigs.md#dfki_pendubot)."""

from __future__ import annotations

from dataclasses import dataclass

from pendsim.params import RigParams, param


@dataclass(frozen=True)
class Params(RigParams):
    """DFKI's identified values; friction and rotor inertia zero, as the leaderboard
    simulates the rig (each kept, so a study can vary it)."""

    m1: float = param(0.5234602302310271, "kg", "link 1 mass (with the motor housings)")
    m2: float = param(0.6255677234174437, "kg", "link 2 mass")
    l1: float = param(0.2, "m", "shoulder to elbow")
    l2: float = param(0.3, "m", "elbow to the end of link 2")
    r1: float = param(0.2, "m", "shoulder to link-1 centre of mass")
    r2: float = param(0.25569305436052964, "m", "elbow to link-2 centre of mass")
    I1: float = param(0.031887199591513114, "kg·m²", "link 1 inertia about the shoulder axis")
    I2: float = param(0.05086984812807257, "kg·m²", "link 2 inertia about the elbow axis")
    g: float = param(9.81, "m/s²", "gravity", check="nonnegative")
    b1: float = param(0.0, "N·m·s/rad", "viscous friction, shoulder", check="finite")
    b2: float = param(0.0, "N·m·s/rad", "viscous friction, elbow", check="finite")
    cf1: float = param(0.0, "N·m", "dry friction, shoulder: cf1·atan(100·q̇1)", check="finite")
    cf2: float = param(0.0, "N·m", "dry friction, elbow: cf2·atan(100·q̇2)", check="finite")
    Ir: float = param(0.0, "kg·m²", "motor rotor inertia", check="nonnegative")
    gr: float = param(6.0, "", "motor gear ratio")
    u_max: float = param(6.0, "N·m", "shoulder torque limit, the input limit")
    encoder_bits: int = param(
        0, "bits", "absolute encoders (0: exact; the rig's are 12)", check="whole"
    )

"""Writing a rig's MJCF from its parameters, and compiling it.

Each rig's ``model.mjcf(rig, params)`` returns the whole MJCF text; every physical number in
it is computed from the rig's ``Params`` in Python, so ``Params`` is the one source of each
value. The shipped ``models/<rig>.xml`` is that text for the documented parameters, written
by ``scripts/generate_models.py`` (a test holds the two equal). The sky, floor, light,
palette and visual settings are shared by all rigs in ``models/common/`` and included; the
pieces two rigs would otherwise write alike (the encoders, a cart's rail) are written here.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING

from pendsim.assets import COMMON_FILES

if TYPE_CHECKING:
    from pendsim.rig import Rig

# MuJoCo refuses a principal inertia below mjMINVAL (1e-15 kg·m²). A point mass therefore
# carries this much about each axis: below 1e-8 of m·l² for every link of the three rigs.
POINT_MASS_INERTIA = 1e-12  # kg·m²
# Cameras: MuJoCo's default vertical field of view, and the video's default aspect (640×480).
FOVY_DEG = 45.0
ASPECT = 4 / 3
FRAME_MARGIN = 1.15  # the framed circle's radius is the reach plus 15 %


TIMESTEP = 0.001  # s: the physics step of every rig but dfki_pendubot (its benchmark's 2 ms)
# Dry friction (a joint's frictionloss) is a soft constraint that steers the joint's
# acceleration towards a reference −b·v and is bounded by ±fc: Coulomb friction −fc·sign(v)
# while the joint slides faster than |a|/b (a: what else accelerates it), held below. b must
# be faster than anything else brakes the joint, or the "friction" pushes a braked joint along
# (MuJoCo's default, b ≈ 100 /s, does this to the cart-pole's belt-driven cart, a −536 /s
# pole). Much faster than needed makes every stick and slip happen within one 1 ms step, and a
# trajectory then moves with fc in kinks, a step at a time, that a least-squares fit cannot
# follow (pendsim identify). Given directly (no stiffness), per rig: the cart-pole's joints
# 5000 /s (its belt drive brakes the cart at 536 /s, and the pole with it); the double
# cart-pole's and the UNAM arm's 300 /s (3.3 ms), 100 times the UNAM shoulder's back-EMF
# braking (2.7 /s), the fastest braking of a joint on those two rigs.
FRICTION_SOLREF = {"belt": "0 -5000", "smooth": "0 -300"}


def num(value: float) -> str:
    """``value`` as the shortest text that reads back as the same double (``12.0`` → ``12``)."""
    value = float(value)
    if value == 0:
        return "0"
    if value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


def vec(values: Iterable[float]) -> str:
    """Numbers separated by spaces, each as :func:`num` writes it."""
    return " ".join(num(v) for v in values)


def actuator_element(
    *, name: str, joint: str, limit: float, dcmotor: tuple[float, float] | None, gain: float
) -> str:
    """The rig's one actuator on ``joint``, bounded to ±``limit``: a native ``<dcmotor>`` with
    ``dcmotor = (K, R')`` (one motor constant, a resistance), or a plain ``<motor>`` of
    ``gear`` ``gain`` where there is no back-EMF."""
    bounds = vec([-limit, limit])
    if dcmotor is not None:
        k, resistance = dcmotor
        return (
            f'<dcmotor name="{name}" joint="{joint}" motorconst="{num(k)}"\n'
            f'             resistance="{num(resistance)}" ctrlrange="{bounds}"/>'
        )
    return f'<motor name="{name}" joint="{joint}" gear="{num(gain)}" ctrlrange="{bounds}"/>'


def include_lines(indent: str = "  ") -> str:
    """The ``<include>`` elements of the shared files."""
    return "\n".join(f'{indent}<include file="{name}"/>' for name in COMMON_FILES)


def keyframes(positions: Mapping[str, Iterable[float]], indent: str = "  ") -> str:
    """A ``<keyframe>`` block: one ``<key>`` per named configuration (qpos in joint order)."""
    keys = "\n".join(
        f'{indent}  <key name="{name}" qpos="{vec(qpos)}"/>' for name, qpos in positions.items()
    )
    return f"{indent}<keyframe>\n{keys}\n{indent}</keyframe>"


def camera_distance(radius: float, *, half_width: float | None = None) -> float:
    """How far a camera with :data:`FOVY_DEG` must stand to see a circle of ``radius`` (and,
    if given, a horizontal half-width) with :data:`FRAME_MARGIN` at :data:`ASPECT`."""
    tangent = math.tan(math.radians(FOVY_DEG) / 2)
    needed = FRAME_MARGIN * radius / tangent
    if half_width is not None:
        needed = max(needed, FRAME_MARGIN * half_width / (tangent * ASPECT))
    return needed


def encoder_numerics(rig: Rig, steps: Mapping[str, float], indent: str = "    ") -> str:
    """The ``<custom>`` numerics holding each sensor's step (``<sensor>_resolution``, what
    the runner rounds to; 0: read exactly), in the rig's sensor order."""
    exact = {j.rate_sensor: 0.0 for j in rig.joints if j.rate_sensor}
    return "\n".join(
        f'{indent}<numeric name="{s}_resolution" data="{num({**steps, **exact}[s])}"/>'
        for s in rig.sensors
    )


def head(
    rig: Rig, steps: Mapping[str, float], *, gravity: float, timestep: float = TIMESTEP
) -> str:
    """What every rig's MJCF opens with, after its comment: ``<mujoco>`` named for the rig,
    radians, inertias as written, the RK4 step ``timestep`` (default :data:`TIMESTEP`; a
    whole fraction of the rig's control period) with ``gravity`` (m/s²,
    down) and contacts off, the shared assets, each encoder's step in ``<custom>``, and the
    default that makes every geom massless to contacts and every site small (the rig's own
    defaults follow, before ``</default>``)."""
    return f"""<mujoco model="{rig.name}">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="{num(timestep)}" integrator="RK4" gravity="0 0 {num(-gravity)}">
    <flag contact="disable"/>
  </option>
{include_lines()}

  <custom>
{encoder_numerics(rig, steps)}
  </custom>

  <default>
    <geom contype="0" conaffinity="0"/>
    <site group="5" size="0.005"/>"""


def tail(rig: Rig, actuator: str) -> str:
    """What every rig's MJCF closes with, after its ``</worldbody>``: its one actuator, an
    encoder per joint (and the velocity sensors it declares) and its equilibria as
    keyframes."""
    return f"""  <actuator>
    {actuator}
  </actuator>

  <sensor>
{encoder_sensors(rig)}
  </sensor>

{keyframes_of(rig)}
</mujoco>
"""


def encoder_sensors(rig: Rig, indent: str = "    ") -> str:
    """One ``jointpos`` sensor per joint, named as the rig declares its encoders, then a
    ``jointvel`` for each joint that declares a velocity sensor."""
    lines = [f'{indent}<jointpos name="{j.sensor}" joint="{j.name}"/>' for j in rig.joints]
    lines += [
        f'{indent}<jointvel name="{j.rate_sensor}" joint="{j.name}"/>'
        for j in rig.joints
        if j.rate_sensor
    ]
    return "\n".join(lines)


def keyframes_of(rig: Rig, indent: str = "  ") -> str:
    """The rig's declared equilibria as ``<keyframe>`` entries."""
    positions = {name: [pose[j] for j in rig.joint_names] for name, pose in rig.equilibria.items()}
    return keyframes(positions, indent)


def rail_defaults(
    *, stop_size: tuple[float, float, float], post_radius: float, indent: str = "    "
) -> str:
    """The ``stop`` and ``post`` default classes of a cart's rail (drawing only)."""
    return (
        f'{indent}<default class="stop">\n'
        f'{indent}  <geom type="box" size="{vec(stop_size)}" material="stop"/>\n'
        f"{indent}</default>\n"
        f'{indent}<default class="post">\n'
        f'{indent}  <geom type="cylinder" size="{num(post_radius)}" material="metal"/>\n'
        f"{indent}</default>"
    )


def rail_geoms(
    *,
    height: float,
    stop: float,
    rail_size: tuple[float, float, float],
    post_offset: float,
    indent: str = "    ",
) -> str:
    """A cart's rail at ``height``: the rail, an end-stop block at ±``stop`` and a post under
    each, ``post_offset`` behind it (drawing only; the stops that act are the slider's
    range)."""
    lines = [
        f'<geom name="rail" type="box" pos="0 0 {num(height)}" size="{vec(rail_size)}"',
        '      material="metal"/>',
    ]
    for side, sign in (("left", -1), ("right", 1)):
        lines.append(
            f'<geom name="stop_{side}" class="stop" pos="{vec([sign * stop, 0, height])}"/>'
        )
    for side, sign in (("left", -1), ("right", 1)):
        ends = [sign * stop, post_offset, 0, sign * stop, post_offset, height]
        lines.append(f'<geom name="post_{side}" class="post" fromto="{vec(ends)}"/>')
    return "\n".join(indent + line for line in lines)

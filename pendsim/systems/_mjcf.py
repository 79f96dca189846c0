"""Writing a rig's MJCF from its parameters, and compiling it.

Each rig's ``model.mjcf(params)`` returns the whole MJCF text; every physical number in it is
computed from the rig's ``Params`` here in Python, so ``Params`` is the one source of each
value. The shipped ``models/<rig>.xml`` is that text for the documented parameters, written
by ``scripts/generate_models.py`` (a test holds the two equal). The sky, floor, light,
palette and visual settings are shared by all rigs in ``models/common/`` and included.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from functools import lru_cache

import mujoco

from pendsim.assets import models_dir

# MuJoCo refuses a principal inertia below mjMINVAL (1e-15 kg·m²). A point mass therefore
# carries this much about each axis: below 1e-8 of m·l² for every link of the three rigs.
POINT_MASS_INERTIA = 1e-12  # kg·m²
# The files every rig includes, relative to models/.
COMMON_FILES = ("common/visual.xml", "common/assets.xml", "common/scene.xml")
# Cameras: MuJoCo's default vertical field of view, and the video's default aspect (640×480).
FOVY_DEG = 45.0
ASPECT = 4 / 3
FRAME_MARGIN = 1.15  # the framed circle's radius is the reach plus 15 %


TIMESTEP = 0.001  # s: every rig's physics step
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


@lru_cache(maxsize=1)
def common_includes() -> dict[str, bytes]:
    """The shared files' contents, by the name the rigs include them under."""
    root = models_dir()
    return {name: (root / name).read_bytes() for name in COMMON_FILES}


def spec_from_text(xml: str) -> mujoco.MjSpec:
    """An ``MjSpec`` from a rig's MJCF text, its shared includes resolved."""
    return mujoco.MjSpec.from_string(xml, include=common_includes())

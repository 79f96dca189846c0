"""A discrete law as code for a rig's own computer: dependency-free C99 in float32 (what an
Arduino Uno computes in), or a JSON description for any other host. No MuJoCo here.

What exports: a linear law (``law.linear()`` is not None), written from the exact arithmetic
of its sample (``linear.sample()``): an affine sample (observer feedback, either estimator
form, with or without integral action) or a PID on one output. A law that is not linear (a
swing-up's plan tracker is time-varying; the energy pump is nonlinear; a switch is two laws)
is refused with :class:`NotExportable`.

The affine sample runs in C as the Python law runs it (:mod:`controllers.affine`), written on
deviations so that float32 never subtracts two large absolute numbers: with
``v = [z; y − y_op; r]``,

    u_raw = o_u + M_u·v,   u = clip(u_raw, ±u_max),   z⁺ = o_z + M_z·v + G·(u − u_raw).

The PID runs its own realisation (:meth:`~controllers.pid.PID.step`), conditional
integration included.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from controllers.affine import AffineSample
from controllers.exceptions import InputError
from controllers.laws import Law, LinearLaw
from controllers.pid import PIDSample

C_FLOAT = np.float32


class NotExportable(InputError):
    """The law has a part that does not export (time-varying or nonlinear)."""


@dataclass(frozen=True)
class AffineStep:
    """One sample of an observer-feedback law on ``v = [z; y − y_op; r]``."""

    y_op: np.ndarray  # (p,)
    matrix_u: np.ndarray  # (nz + p + 1,)
    offset_u: float
    matrix_z: np.ndarray  # (nz, nz + p + 1)
    offset_z: np.ndarray  # (nz,)
    correction: np.ndarray  # (nz,)
    u_max: float

    @property
    def n_state(self) -> int:
        """Length of the law's state ``z``."""
        return len(self.offset_z)


def affine_step(sample: AffineSample, y_op: np.ndarray) -> AffineStep:
    """An affine sample on ``v = [z; y − y_op; r]`` (float64): the readings as deviations
    from ``y_op``."""
    m, nz = sample.n_inputs, sample.n_states
    if m != 1:
        raise NotExportable(f"the C step returns one input; this law drives {m}")
    p = sample.n_outputs
    y_op = np.asarray(y_op, dtype=float)
    rows = np.asarray(sample.matrix, dtype=float)[: m + nz]
    # v = [z; y; r] → [z; y − y_op; r]: the offset takes M_y·y_op
    shifted = np.asarray(sample.offset, dtype=float)[: m + nz] + rows[:, nz : nz + p] @ y_op
    return AffineStep(
        y_op=y_op,
        matrix_u=rows[0],
        offset_u=float(shifted[0]),
        matrix_z=rows[1:],
        offset_z=shifted[1:],
        correction=np.asarray(sample.correction, dtype=float)[:, 0],
        u_max=float(sample.u_max),
    )


def exportable(law: Law) -> LinearLaw:
    """``law`` as the linear law that exports; otherwise :class:`NotExportable`, one line."""
    linear = law.linear()
    if linear is None:
        raise NotExportable(
            f"a {type(law).__name__} is not a linear law (time-varying, nonlinear or switched) "
            "and does not export; export the balance design it hands over to"
        )
    return linear


def check_exportable(law: Law) -> None:
    """Nothing if ``law`` exports; otherwise :class:`NotExportable`, one line."""
    exportable(law)


def state_lines(linear: LinearLaw) -> list[str]:
    """What the exported state holds and what ``r`` means, as lines of the header comment."""
    signals = linear.signals
    match linear.sample():
        case AffineSample() as sample:
            plant = linear.design_model()
            x_op = np.zeros(0) if plant is None else np.asarray(plant.x_op, dtype=float)
            n_int = sum(name.startswith("integral_") for name in sample.state_names)
            return [
                f"State z: {', '.join(sample.state_names)}.",
                "Operating point x_op = "
                + ", ".join(f"{v:.9g}" for v in x_op)
                + f"; u_op = {float(linear.linear_controller().u_op[0]):.9g}.",
                "r: the reference of the integral action (the cart's set point, m)"
                if n_int
                else "r: not used.",
            ]
        case PIDSample() as sample:
            output = signals.outputs[sample.index]
            return [
                f"A PID on {output}: e = r − ({output} − {sample.y_op:.9g}); state: its "
                "integrator and derivative filter."
            ]
        case other:
            raise _unknown(other)


def _unknown(sample: object) -> NotExportable:
    # a linear law whose sample is of a form this module does not write
    return NotExportable(f"no C is written for a sample of the form {type(sample).__name__}")


def _literal(value: float) -> str:
    # the float32 nearest value, written so C reads it back exactly
    return f"{float(C_FLOAT(value)):.9e}f"


def _array(values) -> str:
    return "{" + ", ".join(_literal(v) for v in np.ravel(values)) + "}"


def _identifier(name: str) -> str:
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        raise InputError(f"name must be a C identifier (letters, digits, _); got {name!r}")
    return name


def c_source(law: Law, *, name: str, comment: str) -> tuple[str, str]:
    """``(header, source)`` of the law as C99: ``<name>_state``, ``<name>_init(state)`` and
    ``float <name>_step(state, const float *y, float r)``. ``comment`` (plain text, lines)
    opens the header: what the law is, its period, units and orders."""
    linear = exportable(law)
    name = _identifier(name)
    guard = name.upper() + "_H"
    p = len(law.signals.outputs)
    banner = "\n".join(f" * {line}".rstrip() for line in comment.splitlines())
    match linear.sample():
        case AffineSample() as sample:
            step = affine_step(sample, linear.linear_controller().y_op)
            nz, body = step.n_state, _observer_body(step, name, p)
            fields = f"    float z[{nz}];  /* the law's state, deviations: see above */"
        case PIDSample() as sample:
            nz, body = 2, _pid_body(sample, name, p)
            fields = (
                "    float integral;  /* the integrator's state */\n"
                "    float filtered;  /* the derivative filter's state */"
            )
        case other:
            raise _unknown(other)
    header = f"""/*
{banner}
 *
 * Generated by pendsim export; C99, float32, no dependencies.
 */
#ifndef {guard}
#define {guard}

#define {name.upper()}_DT {_literal(law.dt)}
#define {name.upper()}_N_OUTPUTS {p}
#define {name.upper()}_N_STATE {nz}

typedef struct {{
{fields}
}} {name}_state;

/* Start at the operating point (estimate at x_op, integrator and filter empty). */
void {name}_init({name}_state *s);

/* One sample: y are the {p} readings in the order above (absolute, as the encoders count),
 * r the reference; returns the input to hold until the next sample (saturated). */
float {name}_step({name}_state *s, const float y[{p}], float r);

#endif /* {guard} */
"""
    source = f"""/* {name}.c: see {name}.h. Generated by pendsim export. */
#include "{name}.h"

{body}"""
    return header, source


def _observer_body(step: AffineStep, name: str, p: int) -> str:
    nz = step.n_state
    cols = nz + p + 1
    limit = step.u_max
    clip = (
        f"    u = raw > {_literal(limit)} ? {_literal(limit)} : "
        f"(raw < {_literal(-limit)} ? {_literal(-limit)} : raw);"
        if np.isfinite(limit)
        else "    u = raw;"
    )
    rows = ",\n    ".join(_array(row) for row in step.matrix_z)
    return f"""static const float Y_OP[{p}] = {_array(step.y_op)};
static const float M_U[{cols}] = {_array(step.matrix_u)};
static const float O_U = {_literal(step.offset_u)};
static const float M_Z[{nz}][{cols}] = {{
    {rows}
}};
static const float O_Z[{nz}] = {_array(step.offset_z)};
static const float G[{nz}] = {_array(step.correction)};

void {name}_init({name}_state *s)
{{
    int i;
    for (i = 0; i < {nz}; ++i) {{
        s->z[i] = 0.0f;
    }}
}}

float {name}_step({name}_state *s, const float y[{p}], float r)
{{
    float v[{cols}];
    float raw, u, du;
    int i, j;
    for (i = 0; i < {nz}; ++i) {{
        v[i] = s->z[i];
    }}
    for (i = 0; i < {p}; ++i) {{
        v[{nz} + i] = y[i] - Y_OP[i];
    }}
    v[{cols - 1}] = r;
    raw = O_U;
    for (j = 0; j < {cols}; ++j) {{
        raw += M_U[j] * v[j];
    }}
{clip}
    du = u - raw;
    for (i = 0; i < {nz}; ++i) {{
        float acc = O_Z[i];
        for (j = 0; j < {cols}; ++j) {{
            acc += M_Z[i][j] * v[j];
        }}
        s->z[i] = acc + G[i] * du;
    }}
    return u;
}}
"""


def _pid_body(sample: PIDSample, name: str, p: int) -> str:
    pid, index = sample.pid, sample.index
    limit = pid.u_max
    clip = (
        f"    u = raw > {_literal(limit)} ? {_literal(limit)} : "
        f"(raw < {_literal(-limit)} ? {_literal(-limit)} : raw);"
        if np.isfinite(limit)
        else "    u = raw;"
    )
    return f"""static float sign_of(float x)
{{
    return (float)((x > 0.0f) - (x < 0.0f));
}}

void {name}_init({name}_state *s)
{{
    s->integral = 0.0f;
    s->filtered = 0.0f;
}}

float {name}_step({name}_state *s, const float y[{p}], float r)
{{
    const float e = r - (y[{index}] - {_literal(sample.y_op)});
    const float derivative = (e - s->filtered) / {_literal(pid.tf)};
    const float raw = {_literal(pid.kp)} * e + {_literal(pid.ki)} * s->integral
        + {_literal(pid.kd)} * derivative;
    float u;
{clip}
    /* conditional integration: hold the integrator while saturated the way it pushes */
    if (!(u != raw && sign_of({_literal(pid.ki)} * e) == sign_of(raw))) {{
        s->integral += {_literal(pid.dt)} * e;
    }}
    s->filtered += {_literal(pid.dt / pid.tf)} * (e - s->filtered);
    return u;
}}
"""


def json_description(law: Law) -> dict:
    """The law as plain data (float64): its kind, period, signals and every matrix, plus, for
    an affine sample, the arithmetic the C runs."""
    linear = exportable(law)
    common = {
        "dt": law.dt,
        "outputs": list(law.signals.outputs),
        "inputs": list(law.signals.inputs),
    }
    match linear.sample():
        case PIDSample() as sample:
            pid = sample.pid
            return {
                "kind": "output_pid",
                **common,
                "output": law.signals.outputs[sample.index],
                "y_op": sample.y_op,
                "gains": {"kp": pid.kp, "ki": pid.ki, "kd": pid.kd, "tf": pid.tf},
                "u_max": _finite(pid.u_max),
                "state": ["integral", "filtered"],
                "step": "e = r − (y[output] − y_op); D = (e − w)/tf; u = clip(kp·e + ki·I + "
                "kd·D); I += dt·e unless saturated the way ki·e pushes; w += (dt/tf)·(e − w)",
            }
        case AffineSample() as sample:
            pass
        case other:
            raise _unknown(other)
    plant, feedback = linear.design_model(), linear.state_feedback()
    controller = linear.linear_controller()
    step = affine_step(sample, controller.y_op)
    description = {
        "kind": "affine_sample",
        **common,
        "estimates": list(law.signals.estimates),
        "state": list(sample.state_names),
        "u_max": _finite(linear.u_max),
        "y_op": _list(controller.y_op),
        "u_op": _list(controller.u_op),
    }
    if plant is not None:
        description |= {
            "A": _list(plant.A),
            "B": _list(plant.B),
            "C": _list(plant.C),
            "x_op": _list(plant.x_op),
        }
    if feedback is not None:
        description |= {
            "K": _list(feedback.K),
            "Ci": None if feedback.Ci is None else _list(feedback.Ci),
        }
    description["affine_step"] = {
        "v": "[z; y − y_op; r]",
        "matrix_u": _list(step.matrix_u),
        "offset_u": step.offset_u,
        "matrix_z": _list(step.matrix_z),
        "offset_z": _list(step.offset_z),
        "correction": _list(step.correction),
        "rule": "u_raw = offset_u + matrix_u·v; u = clip(u_raw); "
        "z⁺ = offset_z + matrix_z·v + correction·(u − u_raw)",
    }
    return description


def _list(values) -> list:
    return np.asarray(values, dtype=float).tolist()


def _finite(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


__all__ = [
    "AffineStep",
    "NotExportable",
    "affine_step",
    "c_source",
    "check_exportable",
    "exportable",
    "json_description",
    "state_lines",
]

"""The documented controller designs, computed from the MuJoCo linearisation of each rig.

Every gain here is for ``u = −K·(x − x_op)`` with ``x`` MuJoCo's state ``[qpos; qvel]`` (the
order ``state_names`` gives); weights the reports state in their own coordinates are carried
over with the rig's report map ``T`` (``Q_mujoco = Tᵀ·Q_report·T``). Each :class:`Design` with a
runnable law carries it as ``law`` (a :class:`controllers.laws.ObserverFeedback`).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType

import control
import numpy as np

import controllers as ctl
from controllers.laws import ObserverFeedback, OutputPID
from controllers.swingup import CartPendulumPlant, EnergySwingUp
from pendsim import systems
from pendsim.linearize import Linearization, linearize_system


@dataclass(frozen=True)
class Design:
    """One design: gains, where they live, and the closed-loop poles they give."""

    name: str
    kind: str
    state_names: tuple[str, ...]
    dt: float | None
    discretization: str | None
    closed_loop_poles: np.ndarray
    K: np.ndarray | None = None
    L: np.ndarray | None = None
    L_filter: np.ndarray | None = None
    law: object | None = None  # the runnable discrete law, where the design has one
    gains: dict | None = None  # scalar gains of designs that are not matrices (PID, swing-up)

    def to_json(self) -> dict:
        """The ``pendsim gains --json`` entry: arrays as lists, poles as ``[re, im]`` pairs."""
        out: dict = {
            "kind": self.kind,
            "state_names": list(self.state_names),
            "dt": self.dt,
            "discretization": self.discretization,
        }
        for key in ("K", "L", "L_filter"):
            value = getattr(self, key)
            if value is not None:
                out[key] = np.asarray(value).tolist()
        if self.gains is not None:
            out["gains"] = dict(self.gains)
        out["closed_loop_poles"] = [[float(p.real), float(p.imag)] for p in self.closed_loop_poles]
        return out


def _operating_point(lin: Linearization) -> tuple[np.ndarray, np.ndarray]:
    return lin.x0, lin.C @ lin.x0 + lin.D @ lin.u0


def _sampled_law(
    lin: Linearization, k: np.ndarray, l_gain: np.ndarray, *, u_max: float
) -> ObserverFeedback:
    # State feedback on a one-step-predictor observer, both on MuJoCo's own sampled model.
    x_op, y_op = _operating_point(lin)
    return ObserverFeedback(
        A=lin.A,
        B=lin.B,
        C=lin.C,
        K=k,
        L=l_gain,
        dt=lin.dt,
        x_op=x_op,
        y_op=y_op,
        u_op=lin.u0,
        u_max=u_max,
        form="predictor",
    )


def _report_weights(module: ModuleType, q_report: np.ndarray) -> np.ndarray:
    t = module.REPORT_MAP.matrix
    return t.T @ np.asarray(q_report, dtype=float) @ t


def _observer_poles(a: np.ndarray, l_gain: np.ndarray, c: np.ndarray) -> np.ndarray:
    return np.linalg.eigvals(a - l_gain @ c)


# --- unam_double_pendulum: the thesis's pole placement and observer about up-up -------------
UNAM_CONTROLLER_POLES = (-5 + 1j, -5 - 1j, -14.0, -15.0)
UNAM_OBSERVER_POLES = (-95.0, -96.0, -97.0, -98.0)


def unam_double_pendulum(params: object | None = None) -> dict[str, Design]:
    """Pole placement (Ackermann) and a full-order observer on both encoders, continuous and
    digital (ZOH at 5 ms, poles mapped by e^(p·T)), about up-up."""
    module = systems.unam_double_pendulum
    params = module.Params() if params is None else params
    dt = module.CONTROL_PERIOD
    lin_c = linearize_system(module, at="up_up", params=params)
    lin_d = linearize_system(module, at="up_up", params=params, dt=dt)
    names = lin_c.state_names
    k_c = ctl.acker(lin_c.A, lin_c.B, UNAM_CONTROLLER_POLES)
    l_c = ctl.luenberger(lin_c.A, lin_c.C, UNAM_OBSERVER_POLES)
    k_d = ctl.acker(lin_d.A, lin_d.B, ctl.map_poles(UNAM_CONTROLLER_POLES, dt=dt), dt=dt)
    l_d = ctl.luenberger(lin_d.A, lin_d.C, ctl.map_poles(UNAM_OBSERVER_POLES, dt=dt), dt=dt)
    law = _sampled_law(lin_d, k_d.K, l_d, u_max=params.V_max)
    return {
        "pole_placement": Design(
            "pole_placement", "state_feedback", names, None, None, k_c.poles, K=k_c.K
        ),
        "observer": Design(
            "observer",
            "luenberger",
            names,
            None,
            None,
            _observer_poles(lin_c.A, l_c, lin_c.C),
            L=l_c,
        ),
        "pole_placement_digital": Design(
            "pole_placement_digital",
            "state_feedback",
            names,
            dt,
            "zoh",
            k_d.poles,
            K=k_d.K,
            law=law,
        ),
        "observer_digital": Design(
            "observer_digital",
            "luenberger",
            names,
            dt,
            "zoh",
            _observer_poles(lin_d.A, l_d, lin_d.C),
            L=l_d,
            law=law,
        ),
    }


# --- cartpole: the report's designs at 1 ms on the Tustin model (feed-through ignored) -------
CARTPOLE_PLACEMENT_POLES = (-2.0, -3.0, -4.0, -1000.0)
CARTPOLE_LQR_Q = np.diag([500.0, 0.0, 1000.0, 0.0])  # on (x, ẋ, θ, θ̇)
CARTPOLE_LQR_R = 0.005
CARTPOLE_SERVO_Q = np.diag([2000.0, 0.0, 1000.0, 0.0, 5000.0])  # on (x, ẋ, θ, θ̇, ξ)
CARTPOLE_SERVO_R = 0.015
CARTPOLE_OBSERVER_POLES = (-6.6, -6.6, -275.0, -500.0)
CARTPOLE_PROCESS_NOISE = 10.0  # covariance, entering through the input (G = B)
# The report's PID on θ (volts out), parallel form Kp + Ki·Ts/(z−1) + Kd/(Tf + Ts/(z−1)).
CARTPOLE_PID = {"kp": -571.1, "ki": -9031.0, "kd": -8.698, "tf": 0.001082}


def _pid_closed_loop(a, b, c, pid: ctl.PID, output: int) -> np.ndarray:
    # u = C(z)·(r − y_output): poles of the feedback interconnection with the plant.
    plant = control.ss(a, b, c[output : output + 1, :], 0, pid.dt)
    loop = control.feedback(control.ss(pid.transfer_function()) * plant, 1)
    return np.asarray(loop.poles())


def cartpole(params: object | None = None) -> dict[str, Design]:
    """PID, pole placement, discrete LQR, integral servo, observer, Kalman filter, LQG servo and
    the energy swing-up handing over to the LQG servo."""
    module = systems.cartpole
    params = module.Params() if params is None else params
    dt = module.CONTROL_PERIOD
    lin = linearize_system(module, at="up", params=params)
    a, b, c, _ = ctl.c2d(lin.A, lin.B, lin.C, lin.D, dt=dt, method="tustin")  # D ignored
    names = lin.state_names
    x_op, y_op = _operating_point(lin)
    common = {
        "A": a,
        "B": b,
        "C": c,
        "dt": dt,
        "x_op": x_op,
        "y_op": y_op,
        "u_op": lin.u0,
        "u_max": params.V_max,
    }
    placement = ctl.acker(a, b, ctl.map_poles(CARTPOLE_PLACEMENT_POLES, dt=dt), dt=dt)
    lqr = ctl.dlqr(a, b, _report_weights(module, CARTPOLE_LQR_Q), [[CARTPOLE_LQR_R]], dt=dt)
    q_servo = np.zeros((5, 5))
    q_servo[:4, :4] = _report_weights(module, CARTPOLE_SERVO_Q[:4, :4])
    q_servo[4, 4] = CARTPOLE_SERVO_Q[4, 4]
    slider = np.array([[1.0 if n == "slider" else 0.0 for n in names]])
    servo = ctl.dlqi(a, b, slider, q_servo, [[CARTPOLE_SERVO_R]], dt=dt)
    l_obs = ctl.luenberger(a, c, ctl.map_poles(CARTPOLE_OBSERVER_POLES, dt=dt), dt=dt)
    kalman = ctl.dkalman(a, b, c, [[CARTPOLE_PROCESS_NOISE]], np.eye(c.shape[0]), dt=dt)
    servo_names = (*names, "integral")
    observer_law = ObserverFeedback(K=lqr.K, L=l_obs, form="predictor", **common)
    kalman_law = ObserverFeedback(K=lqr.K, L=kalman.L_filter, form="current", **common)
    lqg_law = ObserverFeedback(K=servo.K, L=kalman.L_filter, form="current", Ci=slider, **common)
    disc = "tustin"
    theta = names.index("hinge")
    pid = ctl.PID(dt=dt, u_max=params.V_max, **CARTPOLE_PID)
    c_u, c_v = module.drive_constants(params)
    plant = CartPendulumPlant(M=params.M, m=params.m, l=params.l, g=params.g, c_u=c_u, c_v=c_v)
    swingup = EnergySwingUp(
        plant=plant,
        balance=lqg_law,
        dt=dt,
        u_max=params.V_max,
        x_index=lin.output_names.index("slider_encoder"),
        theta_index=lin.output_names.index("hinge_encoder"),
        estimate_map=tuple(names.index(n) for n in ("slider", "hinge", "slider_dot", "hinge_dot")),
    )
    lqg_parts = {
        "state_names": servo_names,
        "dt": dt,
        "discretization": disc,
        "closed_loop_poles": np.concatenate(
            [servo.poles, _observer_poles(a, kalman.L_predictor, c)]
        ),
        "K": servo.K,
        "L": kalman.L_predictor,
        "L_filter": kalman.L_filter,
    }
    return {
        "pid": Design(
            "pid",
            "pid",
            ("hinge",),
            dt,
            disc,
            _pid_closed_loop(a, b, c, pid, theta),
            law=OutputPID(pid=pid, output=theta, y_op=float(y_op[theta])),
            gains={k: float(v) for k, v in CARTPOLE_PID.items()},
        ),
        "pole_placement": Design(
            "pole_placement",
            "state_feedback",
            names,
            dt,
            disc,
            placement.poles,
            K=placement.K,
            law=ObserverFeedback(K=placement.K, L=l_obs, **common),
        ),
        "lqr": Design(
            "lqr", "state_feedback", names, dt, disc, lqr.poles, K=lqr.K, law=observer_law
        ),
        "servo": Design(
            "servo",
            "integral_servo",
            servo_names,
            dt,
            disc,
            servo.poles,
            K=servo.K,
            law=ObserverFeedback(K=servo.K, L=l_obs, Ci=slider, **common),
        ),
        "observer": Design(
            "observer",
            "luenberger",
            names,
            dt,
            disc,
            _observer_poles(a, l_obs, c),
            L=l_obs,
            law=observer_law,
        ),
        "kalman": Design(
            "kalman",
            "kalman",
            names,
            dt,
            disc,
            _observer_poles(a, kalman.L_predictor, c),
            L=kalman.L_predictor,
            L_filter=kalman.L_filter,
            law=kalman_law,
        ),
        "lqg": Design("lqg", "lqg_servo", law=lqg_law, **lqg_parts),
        # the swing-up hands over to the LQG servo: its gains are the LQG's
        "swingup": Design(
            "swingup",
            "energy_swingup",
            law=swingup,
            **lqg_parts,
            gains={
                "a_max": swingup.a_max,
                "travel": swingup.travel,
                "catch_angle": swingup.catch_angle,
                "release_angle": swingup.release_angle,
            },
        ),
    }


# --- double_cartpole: pendsim's LQR and observer -------------------------------------------
# Q on (x, θ1, θ2, ẋ, θ̇1, θ̇2): the angles weigh most, the cart's position enough to come back
# to the centre of the 2 m rail, the rates a little to damp; R so that a 0.1 rad lean asks for
# well under the 20 N limit.
DOUBLE_LQR_Q = np.diag([10.0, 100.0, 100.0, 1.0, 1.0, 1.0])
DOUBLE_LQR_R = 0.1
# Observer poles: 4–6× faster than the slowest closed-loop modes, slow enough that 0.1 mm and
# 0.09° quantisation does not turn into large rate estimates.
DOUBLE_OBSERVER_POLES = (-20.0, -22.0, -24.0, -26.0, -28.0, -30.0)


def double_cartpole(params: object | None = None) -> dict[str, Design]:
    """Discrete LQR at 1 ms on the MuJoCo ZOH model and an observer on x, θ1 and φ."""
    module = systems.double_cartpole
    params = module.Params() if params is None else params
    dt = module.CONTROL_PERIOD
    lin = linearize_system(module, at="up", params=params, dt=dt)
    names = lin.state_names
    lqr = ctl.dlqr(lin.A, lin.B, _report_weights(module, DOUBLE_LQR_Q), [[DOUBLE_LQR_R]], dt=dt)
    l_obs = ctl.luenberger(lin.A, lin.C, ctl.map_poles(DOUBLE_OBSERVER_POLES, dt=dt), dt=dt)
    law = _sampled_law(lin, lqr.K, l_obs, u_max=params.u_max)
    return {
        "lqr": Design("lqr", "state_feedback", names, dt, "zoh", lqr.poles, K=lqr.K, law=law),
        "observer": Design(
            "observer",
            "luenberger",
            names,
            dt,
            "zoh",
            _observer_poles(lin.A, l_obs, lin.C),
            L=l_obs,
            law=law,
        ),
    }


DESIGNS = {
    "cartpole": cartpole,
    "double_cartpole": double_cartpole,
    "unam_double_pendulum": unam_double_pendulum,
}


def designs_for(system: str, params: object | None = None) -> dict[str, Design]:
    """Every documented design of ``system``."""
    return DESIGNS[systems.get(system).NAME](params)

"""What a rig declares about itself beyond its mechanics, as plain data: its designs,
experiments, studies, plans, tracking and free response (its tasks: :mod:`pendsim.tasks`).

Each rig folder writes these values (``designs.py``, ``scenarios.py``) and its ``RIG`` carries
them; the machinery that runs them (scenarios, studies, planning, tracking, the suite,
validation) reads them from the rig. Nothing here imports MuJoCo or the machinery.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pendsim.errors import InputError

PURPOSES = ("balance", "swingup", "continuous")  # what a design is for

DISTURBANCE_SHAPES = ("step", "gaussian")
GAUSSIAN_REACH = 8.0  # a Gaussian pulse acts within this many widths of its centre (e^-32)


@dataclass(frozen=True)
class Disturbance:
    """A generalised force on ``joint`` (N or N·m): ``value`` from ``time`` for ``duration``
    s (``shape="step"``), or the pulse ``value·exp(−(t − time)²/(2·duration²))`` centred on
    ``time`` with width ``duration`` (``"gaussian"``: the RealAIGym perturbations), within
    :data:`GAUSSIAN_REACH` widths of its centre."""

    joint: str
    time: float
    value: float
    duration: float = 0.01
    shape: str = "step"

    def __post_init__(self) -> None:
        if self.shape not in DISTURBANCE_SHAPES:
            raise InputError(
                f"disturbance shape must be one of {', '.join(DISTURBANCE_SHAPES)}; "
                f"got {self.shape!r}"
            )
        if not self.duration > 0:
            raise InputError(f"disturbance duration must be > 0 s; got {self.duration}")

    def force(self, t: float) -> float:
        """The force at time ``t``."""
        if self.shape == "step":
            return self.value if self.time <= t < self.time + self.duration else 0.0
        offset = t - self.time
        if abs(offset) > GAUSSIAN_REACH * self.duration:
            return 0.0
        return self.value * math.exp(-(offset**2) / (2 * self.duration**2))


@dataclass(frozen=True, kw_only=True)
class Sensing:
    """How the controller sees the rig: readings rounded to encoder counts (``quantize``), then
    Gaussian noise of σ ``noise_std`` (per sensor, its unit), delayed ``delay_samples``."""

    quantize: bool = True
    noise_std: float | Sequence[float] = 0.0
    delay_samples: int = 0

    def __post_init__(self) -> None:
        if self.delay_samples < 0 or int(self.delay_samples) != self.delay_samples:
            raise InputError(f"delay_samples must be a whole number >= 0; got {self.delay_samples}")
        if np.any(np.asarray(self.noise_std) < 0):
            raise InputError(f"noise_std must be >= 0; got {self.noise_std}")


@dataclass(frozen=True, kw_only=True)
class InputSchedule:
    """An open-loop input: ``level`` (the input's unit) from ``start`` to ``stop`` s, else 0."""

    level: float = 0.0
    start: float = 0.0
    stop: float = math.inf


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """One documented experiment of a rig.

    ``design`` names the law (None: open loop with ``open_loop``'s schedule). ``start`` is in
    the report's coordinates and order. The run settles once every joint of ``settle_joints``
    stays within ``band`` (m or rad) of its target (the ``equilibrium``, with the cart at
    ``reference`` when there is one). ``feedback=False`` runs the design's estimator with its
    input held at the operating point; ``linear_twin`` also runs the law on its own linear
    model (``<state>_linear`` columns).
    """

    name: str
    summary: str
    start: tuple[float, ...]
    duration: float  # s
    design: str | None = None
    open_loop: InputSchedule | None = None
    disturbances: tuple[Disturbance, ...] = ()
    reference: float = 0.0
    input_step: tuple[float, float] | None = None  # (time s, value) added to the input
    sensing: Sensing = field(default_factory=Sensing)
    linear_twin: bool = False
    settle_joints: tuple[str, ...] = ()
    band: float = 0.01
    feedback: bool = True
    equilibrium: str | None = None  # the target (default: the rig's default equilibrium)

    def __post_init__(self) -> None:
        if (self.design is None) == (self.open_loop is None):
            raise InputError(f"scenario {self.name!r} needs exactly one of design or open_loop")


# --- designs: what each is for, and the recipe its gains are computed from ---------------

DISCRETIZATIONS = ("zoh", "tustin")
SHOWS = ("gain", "estimator", "both")


@dataclass(frozen=True, kw_only=True)
class LinearModel:
    """The linear model a design is computed on: MuJoCo's linearisation about equilibrium
    ``at``, either sampled at the control period (``"zoh"``: MuJoCo's own sampled model, the
    input held; ``"tustin"``: the continuous model mapped bilinearly, the feed-through
    ignored) or continuous (``None``: a continuous-time design, with no law to run)."""

    at: str
    discretization: str | None = "zoh"

    def __post_init__(self) -> None:
        if self.discretization is not None and self.discretization not in DISCRETIZATIONS:
            raise InputError(
                f"discretization must be None or one of {', '.join(DISCRETIZATIONS)}; "
                f"got {self.discretization!r}"
            )


@dataclass(frozen=True)
class Placement:
    """State feedback placing the loop's poles (continuous time, s-plane; a discrete design
    maps them by ``z = e^(p·Ts)``) by Ackermann's formula."""

    poles: tuple[complex, ...]


@dataclass(frozen=True)
class LQR:
    """Discrete LQR with the diagonal weight ``q`` on the report's state (carried over to
    MuJoCo's by the report map) and ``r`` on the input."""

    q: tuple[float, ...]
    r: float


@dataclass(frozen=True)
class LQI:
    """Discrete LQR with integral action on the position of joint ``integrate`` (MATLAB lqi):
    ``q`` on the report's state, ``q_integral`` on the integrator, ``r`` on the input."""

    q: tuple[float, ...]
    q_integral: float
    r: float
    integrate: str


@dataclass(frozen=True)
class Luenberger:
    """A full-order observer on every encoder with its poles at ``poles`` (continuous time;
    mapped by ``z = e^(p·Ts)`` for a discrete design); the law feeds back its prediction."""

    poles: tuple[complex, ...]


@dataclass(frozen=True)
class Kalman:
    """The steady-state Kalman filter: process noise ``process_noise`` (a covariance) through
    the input, measurement noise ``measurement_noise``·I or one variance per reading; the law
    feeds back its current estimate, predicted across readings ``delay`` s old (whole periods)."""

    process_noise: float
    measurement_noise: float | tuple[float, ...] = 1.0
    delay: float = 0.0


@dataclass(frozen=True)
class Measured:
    """No estimator: the rig measures its whole state (an encoder and a velocity sensor on
    every joint); the law feeds back the readings (``C`` square and invertible)."""


@dataclass(frozen=True, kw_only=True)
class Balance:
    """A balance design: the state feedback ``gain`` on the ``estimator``'s estimate, computed
    on ``model``, holding equilibrium ``model.at``.

    ``shows`` says what ``pendsim gains`` reports of it (the gain, the estimator, or both, with
    the closed-loop poles of what it shows). A continuous model, or a missing gain or
    estimator, gives a design with no law to run (a report's continuous-time gain). ``start``
    is where its documented runs begin (report coordinates; None: 0.05 rad off the goal on
    every pendulum angle).
    """

    name: str
    kind: str
    summary: str
    model: LinearModel
    gain: Placement | LQR | LQI | None
    estimator: Luenberger | Kalman | Measured | None
    shows: str = "gain"
    start: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if self.shows not in SHOWS:
            raise InputError(f"shows must be one of {', '.join(SHOWS)}; got {self.shows!r}")

    @property
    def goal(self) -> str:
        """The equilibrium it holds."""
        return self.model.at

    @property
    def runs(self) -> bool:
        """Whether it has a discrete law: a sampled model, a gain and an estimator."""
        return self.model.discretization is not None and None not in (self.gain, self.estimator)

    @property
    def purpose(self) -> str:
        """``"balance"``, or ``"continuous"`` for a gain with no law to run."""
        return "balance" if self.runs else "continuous"

    duration = None  # a study's own run length


@dataclass(frozen=True, kw_only=True)
class PIDDesign:
    """A PID on the encoder of joint ``output`` (``gains``: kp, ki, kd, tf), with its
    closed-loop poles computed on ``model`` (whose equilibrium it holds)."""

    name: str
    summary: str
    output: str
    gains: tuple[tuple[str, float], ...]
    model: LinearModel
    start: tuple[float, ...] | None = None
    kind: str = "pid"
    runs = True
    purpose = "balance"
    duration = None

    @property
    def goal(self) -> str:
        """The equilibrium it holds."""
        return self.model.at


@dataclass(frozen=True, kw_only=True)
class PlannedSwingup:
    """A swing-up along the shipped plan ``plan`` (``<start>-<goal>``), followed with the
    rig's tracking (time-varying LQR and Kalman filter) and caught by design ``balance`` once
    every pendulum encoder reads within ``catch`` rad of the goal (handed back beyond
    ``release``); a study's run of it lasts ``duration`` s."""

    name: str
    summary: str
    plan: str
    balance: str
    catch: float
    release: float
    duration: float
    kind: str = "planned_swingup"
    runs = True
    purpose = "swingup"

    @property
    def start(self) -> str:
        """The equilibrium it starts from."""
        return self.plan.split("-")[0]

    @property
    def goal(self) -> str:
        """The equilibrium it brings the rig to."""
        return self.plan.split("-")[1]


@dataclass(frozen=True, kw_only=True)
class MPCSwingup(PlannedSwingup):
    """A swing-up re-planning along ``plan`` (:mod:`controllers.predictive`): nonlinear MPC on
    the twin, ``iterations`` SQP steps each ``step`` s (its latency), ``horizon`` s ahead;
    ``rejoins``: the times a lost run may rejoin the plan before rest; ``delay``: Kalman's;
    ``reading_age``: s, the readings' age unknown up to it, found on line (0: fresh);
    ``rail_margin``: m the MPC keeps a cart inside the rail's ends."""

    horizon: float
    step: float
    iterations: int = 1
    rejoins: float = 4  # math.inf: no limit
    delay: float = 0.0
    reading_age: float = 0.0
    rail_margin: float = 0.01
    kind: str = "mpc_swingup"


@dataclass(frozen=True, kw_only=True)
class PlanFreeSwingup:
    """What every swing-up with no plan declares: from equilibrium ``start`` (a study's) to
    ``goal``, caught by design ``balance`` inside ``catch`` rad of the goal (handed back beyond
    ``release``); a study's run of it lasts ``duration`` s."""

    name: str
    summary: str
    start: str
    goal: str
    balance: str
    catch: float
    release: float
    duration: float
    runs = True
    purpose = "swingup"


@dataclass(frozen=True, kw_only=True)
class EnergySwingup(PlanFreeSwingup):
    """A cart-pendulum swung up by energy pumping (:class:`controllers.swingup.EnergyPump` on
    ``plant(params)``, the point-mass cart-pole and its drive)."""

    plant: Callable[[Any], Any]
    kind: str = "energy_swingup"


@dataclass(frozen=True, kw_only=True)
class SampledSwingup(PlanFreeSwingup):
    """A swing-up from any state (:mod:`controllers.sampling`): MPPI on the twin, ``samples``
    input sequences of σ ``spread`` about the last (a share ``colored`` of them correlated
    over ``correlation`` s), weighed at ``temperature``, each ``step`` s (its latency),
    ``horizon`` s ahead, in Runge–Kutta substeps of at most ``substep`` s; ``weights``: the
    cost's (``angle``, ``rate``, ``near``, ``terminal``, ``effort``, ``miss``, ``up``,
    ``spin``, ``energy``, ``catch_rate``); ``link_weights``: each link's weight in the angle
    term (its length: the tip's height); ``guided``: near the goal, the balance design's LQR
    on the twin tried among the sequences."""

    horizon: float
    step: float
    samples: int
    spread: float
    temperature: float
    substep: float = 0.005
    colored: float = 0.0
    correlation: float = 0.05
    weights: tuple[tuple[str, float], ...] = ()
    link_weights: tuple[float, ...] = ()
    guided: bool = False
    kind: str = "sampled_swingup"


DesignSpec = Balance | PIDDesign | PlannedSwingup | EnergySwingup | MPCSwingup | SampledSwingup


@dataclass(frozen=True)
class ModelLevel:
    """One parameter the RealAIGym model criterion varies, over 21 evenly spaced levels from
    ``low`` to ``high``: factors of the documented value (``relative``) or the value itself;
    ``label`` is what the level means (``"m1·r1"`` varied through ``r1`` with ``m1`` kept)."""

    param: str
    low: float
    high: float
    relative: bool = True
    label: str = ""

    @property
    def name(self) -> str:
        """What the level is called in the study's tables."""
        return self.label or self.param


@dataclass(frozen=True, kw_only=True)
class StudySetup:
    """How a rig's Monte Carlo studies are set up.

    ``plane``/``span``: the two report states the region-of-attraction map spans and its half
    width along each (report units); ``perturbed``/``sizes``: the report states the trials
    perturb (each uniformly in ±size) and the smallest and largest size tried;
    ``model_factors``: the ``Params`` the robustness study scales by ±30 %;
    ``encoder_factors``: the ``Params`` setting encoder resolution (counts are divided, steps
    multiplied, by up to 16); ``impulse``: the largest kick (N·m or N for 10 ms) it tries;
    ``noise_counts``: the largest reading noise, in encoder counts; ``delay``: the largest
    input delay, in samples; the rest is the success criterion and run length.
    ``benchmark_model``: the parameters the RealAIGym model criterion varies, where the rig
    has the leaderboard's own (empty: every ``model_factors`` entry, ×0.75 … ×1.25).
    """

    plane: tuple[str, str]
    span: tuple[float, float]
    perturbed: tuple[str, ...]
    sizes: tuple[float, float]
    model_factors: tuple[str, ...]
    encoder_factors: tuple[str, ...]
    impulse: float
    noise_counts: float = 4.0
    delay: int = 20
    duration: float = 5.0  # s
    settle_band: float = 0.05  # rad
    hold: float = 1.0  # s
    fail_band: float | None = math.pi / 2  # rad; None: no run fails on a joint's excursion
    benchmark_model: tuple[ModelLevel, ...] = ()


@dataclass(frozen=True, kw_only=True)
class PlanSpec:
    """A transition a rig plans: from and to equilibria, the horizon (s), the collocation
    interval (s, a whole number of control periods) and, on a cart rig, the largest cart
    excursion allowed (m); ``label`` tells a second plan of a transition from the first."""

    start: str
    goal: str
    horizon: float
    interval: float
    x_max: float | None = None
    # easier (horizon, x_max) problems solved first, on a coarse grid: each the next's guess
    stages: tuple[tuple[float, float | None], ...] = ()
    label: str = ""

    @property
    def name(self) -> str:
        """``<start>-<goal>[-<label>]``, the plan's file name."""
        return f"{self.start}-{self.goal}" + (f"-{self.label}" if self.label else "")


@dataclass(frozen=True, kw_only=True)
class Tracking:
    """How a rig follows its plans: time-varying LQR, weights ``q_report`` (the diagonal, on
    the report's state) and ``r_weight``, on a time-varying Kalman filter. Its process noise:
    an input error of σ ``input_noise`` (the input's unit) and the model's acceleration error
    on every rate, σ ``model_noise`` (rad/s² or m/s², white: (model_noise·dt)² a period). Its
    measurement noise: the encoders' rounding (count²/12), a measured rate's σ ``rate_noise``."""

    q_report: tuple[float, ...]
    r_weight: float
    input_noise: float
    rate_noise: float = 0.0
    model_noise: float = 0.0


@dataclass(frozen=True, kw_only=True)
class FreeResponse:
    """The free-response check ``pendsim validate`` makes: the rig released at rest from
    ``start`` (report coordinates) with no input and the joints in ``held`` held where they
    start (a cart clamped to its rail), for ``duration`` s; the report angles ``angles`` are
    compared, crest to crest, with a recording."""

    start: tuple[float, ...]
    angles: tuple[str, ...]
    summary: str
    held: tuple[str, ...] = ()
    duration: float = 15.0


__all__ = [
    "DISCRETIZATIONS",
    "DISTURBANCE_SHAPES",
    "LQI",
    "LQR",
    "PURPOSES",
    "SHOWS",
    "Balance",
    "DesignSpec",
    "Disturbance",
    "EnergySwingup",
    "FreeResponse",
    "InputSchedule",
    "Kalman",
    "LinearModel",
    "Luenberger",
    "MPCSwingup",
    "Measured",
    "ModelLevel",
    "PIDDesign",
    "Placement",
    "PlanFreeSwingup",
    "PlanSpec",
    "PlannedSwingup",
    "SampledSwingup",
    "Scenario",
    "Sensing",
    "StudySetup",
    "Tracking",
]

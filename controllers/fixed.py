"""An observer-feedback law in fixed point, for a processor without floating point (an AVR):
int16 × int16 → int32 multiply-accumulates, a shift per row (and per group of small
coefficients), saturation where a derived bound does not already exclude overflow. No MuJoCo
here.

The law is the affine sample of :mod:`controllers.export` (``v = [z; y − y_op; r]``), rewritten
in two ways before it is rounded:

- **the applied input as an input**: ``z⁺ = o_z + M_z·v + G·(u − u_raw)`` becomes
  ``z⁺ = (o_z − G·o_u) + (M_z − G·M_u)·v + G·u`` (the same map), so the state rows take the
  saturated ``u`` (an int16) rather than the unbounded ``u_raw``;
- **increments** (the δ form): ``z⁺ = z + Δ(v, u)``, the identity kept exact in 32 bits. At a
  fast sample rate ``M_z ≈ I``; rounding ``I + small`` to 16 bits would move the controller's
  poles, rounding ``small`` moves them by 2⁻¹⁵ of ``small``;
- **innovations**: a reading that measures a state directly enters as ``y − y_op − z_j``
  (see :func:`fixed_step`), the state kept in units of a power-of-two fraction of the
  reading's count so that the subtraction is exact.

Integers (each signal ``x = q·s`` with a scale ``s`` of its own):

- a reading: its encoder count relative to the operating point's (``s`` = one count), saturated
  at its declared range; a reading that is not counted (a rate) is rounded to ``s`` = range/2¹⁴;
- the state: ``Z`` int32 with ``z = Z·s/2¹⁶``, ``|Z| ≤ 2³⁰ − 1`` (its range is 2¹⁴ of ``s``); a
  row multiplies its high word, rounded: ``(Z + 2¹⁵) >> 16``;
- the reference ``r``: int16 with ``s`` = range/2¹⁵; the input: int16, ±32767 is ±``u_max``.

Each row ``acc = O + Σ c_j·q_j`` has int16 coefficients ``c_j = round(α_j·2^k)``, ``α_j`` the
real coefficient in the row's output units per unit of ``q_j``, and the largest shift ``k`` with
``max|c_j| ≤ 32767`` and ``|O| + Σ|c_j|·max|q_j| ≤ 2³¹ − 1``: no partial sum can overflow.
Coefficients more than 2^:data:`SPREAD` smaller than the row's largest are summed in groups of
their own at a finer scale, each group's sum shifted once (rounded) into ``acc`` (:class:`Row`).
The input is ``acc >> k`` (rounded: ``O`` holds ``2^(k−1)``), saturated at ±32767 (the input
limit); a state takes ``Z + (acc >> k)``, saturated at ±(2³⁰ − 1). Exact zeros are skipped.

:meth:`FixedStep.evaluate` runs that integer arithmetic in Python, exactly as the C does;
:meth:`FixedStep.bound` bounds its difference from the float64 law, term by term, for one
sample taken from the same state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from controllers.export import AffineStep, NotExportable
from controllers.laws import Law, Opaque, Signals, Step

INT16 = 32767
STATE_LIMIT = 2**30 - 1  # |Z|: a sum of two such values fits an int32
ACC_LIMIT = 2**31 - 1
SPREAD = 10  # bits: a group holds coefficients within 2^SPREAD of its largest
STATE_FRACTION = 16  # bits of Z below the high word a row multiplies
HALF_WORD = 2 ** (STATE_FRACTION - 1)  # a row multiplies the high word rounded
STATE_WORD = 2**14  # |Z >> 16| ≤ 2¹⁴: a state's range in units of its scale
REFERENCE_WORD = 2**15
MIN_INNOVATION = 256  # the least an innovation's range is, in its reading's units
COUNT_LIMIT = 2**30  # the counts the step takes are within ±2³⁰ (an encoder's counter)


@dataclass(frozen=True)
class Row:
    """One row: ``acc = offset + Σ_g (Σ_{j in g} coefficients_j·q_j) >> g``, the terms grouped
    by their ``term_shifts``, then ``acc >> shift`` (a negative shift shifts left);
    ``saturate``: the shifted value needs clamping (a state row's increment at ±(2³⁰ − 1); the
    input row always clamps at ±32767). ``alpha`` are the real coefficients the integers stand
    for (the row's output units per unit of ``q``).

    A group's shift keeps small coefficients' precision in a row whose large ones set a coarse
    ``shift`` (an observer's state row takes a reading's count with a gain tens of thousands
    of times its other coefficients): each coefficient keeps at least 15 − :data:`SPREAD` bits,
    and a group costs one shift of its sum."""

    alpha: tuple[float, ...]
    coefficients: tuple[int, ...]
    term_shifts: tuple[int, ...]
    offset: int
    shift: int
    saturate: bool

    def groups(self) -> list[tuple[int, list[int]]]:
        """``(shift, columns)`` of each group of nonzero terms, the row's own first."""
        pairs = zip(self.term_shifts, self.coefficients, strict=True)
        terms = [(s, j) for j, (s, c) in enumerate(pairs) if c]
        return [(g, [j for s, j in terms if s == g]) for g in sorted({s for s, _ in terms})]


@dataclass(frozen=True, eq=False)
class FixedStep:
    """The fixed-point sample (see the module docstring). ``q`` orders the multiplied
    integers as ``[Z >> 16 (nz); reading counts (p); r]``, and a state row takes ``u`` last."""

    step: AffineStep
    reading_scale: np.ndarray  # (p,) physical units per count
    reading_op: np.ndarray  # (p,) int: the operating point's count
    reading_limit: np.ndarray  # (p,) int: |count − op| saturates here
    measures: np.ndarray  # (p,) int: the state a reading measures (its innovation), or −1
    innovation_shift: np.ndarray  # (p,) int: counts × 2^shift are in that state's units
    innovation_limit: np.ndarray  # (p,) int: |innovation| saturates here
    state_scale: np.ndarray  # (nz,) physical units per unit of Z >> 16
    reference_scale: float
    input_scale: float  # u_max / 32767
    u_row: Row
    z_rows: tuple[Row, ...]

    @property
    def n_state(self) -> int:
        """Length of the law's state."""
        return len(self.z_rows)

    @property
    def n_readings(self) -> int:
        """How many readings the step takes."""
        return len(self.reading_scale)

    def encode_state(self, z) -> np.ndarray:
        """The float state ``z`` as ``Z`` (int64 array holding int32 values), rounded."""
        raw = np.rint(np.asarray(z, dtype=float) / self.state_scale * 2**STATE_FRACTION)
        return np.clip(raw, -STATE_LIMIT, STATE_LIMIT).astype(np.int64)

    def decode_state(self, Z) -> np.ndarray:
        """``Z`` as the float state it stands for."""
        return np.asarray(Z, dtype=float) * self.state_scale / 2**STATE_FRACTION

    def counts(self, y) -> np.ndarray:
        """Readings in physical units as the counts the step takes (each rounded to its
        scale: exact for an encoder's reading)."""
        return np.rint(np.asarray(y, dtype=float) / self.reading_scale).astype(np.int64)

    def encode_reference(self, r: float) -> int:
        """``r`` as the int16 the step takes (rounded, saturated)."""
        return int(np.clip(np.rint(r / self.reference_scale), -INT16, INT16))

    def evaluate(self, Z, counts, r_q: int) -> tuple[int, np.ndarray]:
        """One step in exact integer arithmetic, as the C runs it: ``(u_q, Z⁺)``."""
        Z = [int(v) for v in Z]
        words = [(z + HALF_WORD) >> STATE_FRACTION for z in Z]
        readings = []
        for m, count in enumerate(counts):
            d = _clamp(int(count) - int(self.reading_op[m]), int(self.reading_limit[m]))
            j = int(self.measures[m])
            if j >= 0:  # the innovation: the reading less the state it measures
                d = _clamp(d * 2 ** int(self.innovation_shift[m]) - words[j],
                           int(self.innovation_limit[m]))  # fmt: skip
            readings.append(d)
        q = [*words, *readings, int(r_q)]
        u_q = _shifted(_accumulate(self.u_row, q), self.u_row, INT16)
        nxt = []
        for z, row in zip(Z, self.z_rows, strict=True):
            increment = _shifted(_accumulate(row, [*q, u_q]), row, STATE_LIMIT)
            nxt.append(_clamp(z + increment, STATE_LIMIT))
        return u_q, np.array(nxt, dtype=np.int64)

    def bound(self, z, y, r: float) -> tuple[float, np.ndarray]:
        """How far this step's ``u`` and decoded ``z⁺`` can be from the float64 law's, one
        sample from the same state ``z`` (encoded by :meth:`encode_state`) and readings
        ``y`` (physical), with every signal inside its range; term by term, in physical
        units: the state's rounding to ``Z`` and to its high word, a reading's
        rounding to its scale (none for a count), each coefficient's and offset's rounding
        (half a unit of ``2^-k``), the row's own rounding (half an output unit), and, for a
        state row, the input's own error carried by its coefficient."""
        nz = self.n_state
        z = np.asarray(z, dtype=float)
        counts = self.counts(y)
        reading_error = np.abs(np.asarray(y, dtype=float) - counts * self.reading_scale)
        word_error = 0.5 + 2.0**-STATE_FRACTION  # the high word's and Z's roundings
        size = np.abs(counts - self.reading_op).astype(float)
        error = reading_error / self.reading_scale
        for m, j in enumerate(self.measures):
            if j >= 0:  # an innovation, in its state's units
                unit = self.state_scale[j] / self.reading_scale[m]
                size[m] = abs((counts[m] - self.reading_op[m]) / unit - z[j] / self.state_scale[j])
                size[m] += 1
                error[m] = error[m] / unit + word_error
        q_size = np.concatenate(
            [np.abs(z) / self.state_scale + 1, size, [abs(r) / self.reference_scale + 1]]
        )
        # each multiplied integer's error, in its own units
        q_error = np.concatenate([np.full(nz, word_error), error, [0.5]])
        bound_u = self.input_scale * _row_bound(self.u_row, q_size, q_error)
        u_error = bound_u / self.input_scale
        bound_z = np.empty(nz)
        for i, row in enumerate(self.z_rows):
            inner = _row_bound(row, np.append(q_size, INT16), np.append(q_error, u_error))
            units = self.state_scale[i] / 2**STATE_FRACTION
            bound_z[i] = units * (inner + 0.5)  # + the start's own rounding to Z
        return float(bound_u), bound_z


def _accumulate(row: Row, q: list[int]) -> int:
    acc = row.offset
    for shift, columns in row.groups():
        part = 0
        for j in columns:
            part += row.coefficients[j] * q[j]
            if abs(part) > ACC_LIMIT:
                raise OverflowError("a partial sum left int32: the derived bound is wrong")
        acc += (part + (1 << shift >> 1)) >> shift  # rounded: a floor's bias would integrate
        if abs(acc) > ACC_LIMIT:
            raise OverflowError("a partial sum left int32: the derived bound is wrong")
    return acc


def _shifted(acc: int, row: Row, limit: int) -> int:
    # acc >> k, or acc·2^-k for a negative k (clamped first where it could overflow),
    # saturated at ±limit where the row says so
    if row.shift >= 0:
        value = acc >> row.shift
    else:
        if row.saturate:
            acc = _clamp(acc, (limit >> -row.shift) + 1)
        value = acc * 2**-row.shift
    return _clamp(value, limit) if row.saturate else value


def _clamp(value: int, limit: int) -> int:
    return max(-limit, min(limit, value))


def _row_bound(row: Row, q_size: np.ndarray, q_error: np.ndarray) -> float:
    # in the row's output units: each term's real coefficient times its integer's error, its
    # coefficient's rounding (half a unit of 2^-(k + g)) times the integer, a group's rounding
    # where it shifts (half a unit of 2^-k); the offset's rounding; the row's own rounding
    alpha = np.abs(np.asarray(row.alpha, dtype=float))
    used = alpha != 0
    unit = 2.0**-row.shift
    resolution = unit * 2.0 ** -np.asarray(row.term_shifts, dtype=float)
    floors = sum(1 for shift, _ in row.groups() if shift > 0)
    return float(
        np.sum(alpha[used] * q_error[used])
        + 0.5 * np.sum(resolution[used] * q_size[used])
        + 0.5 * unit * floors
        + 0.5 * unit
        + (0.5 if row.shift > 0 else 0.0)  # exact for a left shift
    )


def _power_of_two_above(value: float) -> float:
    return 2.0 ** math.ceil(math.log2(value))


def _row(alpha: np.ndarray, beta: float, q_limit: np.ndarray, *, limit: int | None) -> Row:
    # the largest shift whose coefficients fit int16 and whose sums cannot overflow; the
    # terms grouped from the largest down, a group spanning at most SPREAD bits, each group
    # at the shift that gives its largest coefficient the full int16
    magnitude = np.abs(alpha)
    top = float(np.max(magnitude)) if alpha.size else 0.0
    k = math.floor(math.log2(INT16 / top)) if top > 0 else 0
    with np.errstate(divide="ignore"):
        best = np.where(magnitude > 0, np.floor(np.log2(INT16 / magnitude)), np.inf)
    while True:
        extra = np.clip(best - k, 0, 24)
        term = np.zeros(len(alpha), dtype=np.int64)
        base = None
        for j in np.argsort(extra, kind="stable"):
            if not np.isfinite(best[j]):
                continue
            if base is None or extra[j] - base >= SPREAD:
                base = int(extra[j])
            term[j] = base
        c = np.rint(alpha * 2.0 ** (k + term)).astype(np.int64)
        rounding = 2 ** (k - 1) if k > 0 else 0
        offset = int(np.rint(beta * 2.0**k)) + rounding
        parts = {g: int(np.sum((np.abs(c) * q_limit)[term == g])) for g in set(term.tolist())}
        reach = abs(offset) + sum(part >> g for g, part in parts.items())
        if (
            np.max(np.abs(c), initial=0) <= INT16
            and max(parts.values(), default=0) <= ACC_LIMIT
            and reach <= ACC_LIMIT
        ):
            break
        k -= 1
    # the input row always saturates (at the input limit); a state row where its reach can
    # pass the state's limit
    shifted_reach = reach >> k if k >= 0 else reach << -k
    saturate = limit is None or shifted_reach > limit
    return Row(
        alpha=tuple(float(v) for v in alpha),
        coefficients=tuple(int(v) for v in c),
        term_shifts=tuple(int(v) for v in term),
        offset=offset,
        shift=k,
        saturate=saturate,
    )


def fixed_step(
    step: AffineStep,
    *,
    reading_step: np.ndarray,
    reading_range: np.ndarray,
    state_range: np.ndarray,
    reference_range: float = 1.0,
    measures: np.ndarray | None = None,
    innovation_range: np.ndarray | None = None,
) -> FixedStep:
    """``step`` in fixed point, scaled from the signals' ranges (each the largest deviation it
    is to carry, physical units): ``reading_step`` is each reading's count (0: not counted),
    ``state_range`` each state's, ``reference_range`` r's. ``measures[m]`` is the state that
    reading ``m`` reads directly (``y_m − y_op_m = z_j``; −1: none): the law then takes the
    innovation ``y_m − y_op_m − z_j`` (range ``innovation_range[m]``) instead of the reading.

    The innovation is the same map (``M_y·y + M_z·z = M_y·(y − z) + (M_z + M_y)·z``) but not
    the same integers: an observer's gains on a reading and on the state it reads nearly
    cancel, and rounded apart they would not — at 1 kHz, poles 0.002 from the unit circle
    move out of it."""
    nz, p = step.n_state, len(step.y_op)
    reading_step = np.asarray(reading_step, dtype=float)
    reading_range = np.asarray(reading_range, dtype=float)
    state_range = np.asarray(state_range, dtype=float)
    if reading_step.shape != (p,) or reading_range.shape != (p,) or state_range.shape != (nz,):
        raise NotExportable(
            f"expected {p} reading steps and ranges and {nz} state ranges; got "
            f"{reading_step.shape}, {reading_range.shape}, {state_range.shape}"
        )
    if not (np.all(reading_range > 0) and np.all(state_range > 0) and reference_range > 0):
        raise NotExportable("every signal's range must be > 0")
    if not np.isfinite(step.u_max):
        raise NotExportable("a fixed-point law needs a finite input limit (its int16 full scale)")
    state_scale = np.array([_power_of_two_above(v) / STATE_WORD for v in state_range])
    counted = reading_step > 0
    reading_scale = np.where(
        counted, reading_step, [_power_of_two_above(v) / STATE_WORD for v in reading_range]
    )
    reading_op = np.rint(step.y_op / reading_scale).astype(np.int64)
    reading_limit = np.minimum(INT16, np.ceil(reading_range / reading_scale)).astype(np.int64)
    measures = np.full(p, -1) if measures is None else np.array(measures, dtype=np.int64)
    innovation_shift = np.zeros(p, dtype=np.int64)
    innovation_limit = np.zeros(p, dtype=np.int64)
    matrix_u = np.array(step.matrix_u, dtype=float)
    matrix_z = np.array(step.matrix_z, dtype=float)
    for m, j in enumerate(measures):
        if j < 0:
            continue
        if j in measures[:m]:  # a state read twice takes one innovation
            measures[m] = -1
            continue
        # the state in units of 2^-t counts (its range within 2¹⁴ of them); t ≤ 14 keeps
        # counts·2^t of a saturated reading inside int32
        t = math.floor(math.log2(STATE_WORD * reading_scale[m] / state_range[j]))
        if not 0 <= t <= 14 or innovation_range is None:
            measures[m] = -1
            continue
        state_scale[j] = reading_scale[m] / 2**t
        innovation_shift[m] = t
        # at least MIN_INNOVATION of the reading's own units (counts, or its scale)
        innovation_limit[m] = min(
            INT16, max(math.ceil(innovation_range[m] / state_scale[j]), MIN_INNOVATION * 2**t)
        )
        for matrix in (matrix_u[None, :], matrix_z):  # M_y·y + M_z·z → M_y·e + (M_z + M_y)·z
            matrix[:, j] += matrix[:, nz + m]
    innovation = measures >= 0
    reference_scale = _power_of_two_above(reference_range) / REFERENCE_WORD
    input_scale = step.u_max / INT16
    # the offsets take the fraction of y_op that the counts' operating point leaves out
    residue = reading_op * reading_scale - step.y_op
    column_scale = np.where(innovation, state_scale[np.maximum(measures, 0)], reading_scale)
    scales = np.concatenate([state_scale, column_scale, [reference_scale]])
    column_limit = np.where(innovation, innovation_limit, reading_limit)
    limits = np.concatenate([np.full(nz, STATE_WORD), column_limit, [INT16]])
    u_row = _row(
        matrix_u * scales / input_scale,
        (step.offset_u + matrix_u[nz : nz + p] @ residue) / input_scale,
        limits,
        limit=None,
    )
    # the applied input as an input, and increments (see the module docstring)
    matrix = matrix_z - np.outer(step.correction, matrix_u)
    matrix[:, :nz] -= np.eye(nz)
    offset = step.offset_z - step.correction * step.offset_u + matrix[:, nz : nz + p] @ residue
    z_rows = []
    for i in range(nz):
        units = state_scale[i] / 2**STATE_FRACTION
        alpha = np.append(matrix[i] * scales, step.correction[i] * input_scale) / units
        z_rows.append(_row(alpha, offset[i] / units, np.append(limits, INT16), limit=STATE_LIMIT))
    return FixedStep(
        step=step,
        reading_scale=reading_scale,
        reading_op=reading_op,
        reading_limit=reading_limit,
        measures=measures,
        innovation_shift=innovation_shift,
        innovation_limit=innovation_limit,
        state_scale=state_scale,
        reference_scale=reference_scale,
        input_scale=input_scale,
        u_row=u_row,
        z_rows=tuple(z_rows),
    )


@dataclass(frozen=True, eq=False)
class FixedLaw(Opaque):
    """A :class:`FixedStep` as a law the simulator runs (one run at a time), in exact integer
    arithmetic: its state is ``Z`` (int64 array), readings in physical units are turned into
    counts, the input is ``u_q·u_max/32767``. Made by :meth:`of`."""

    fixed: FixedStep
    dt: float
    signals: Signals  # what it reads and drives; it reports no estimate

    @classmethod
    def of(cls, fixed: FixedStep, law: Law) -> FixedLaw:
        """The fixed-point law of ``fixed``, made from ``law`` (its period and signals)."""
        signals = law.signals.without_estimates()
        return cls(fixed=fixed, dt=law.dt, signals=signals)

    def initial_state(self, batch: int | None = None) -> np.ndarray:
        """All zero: the estimate at the operating point, the integrators empty."""
        if batch is not None:
            raise NotExportable("the fixed-point law runs one run at a time")
        return np.zeros(self.fixed.n_state, dtype=np.int64)

    def step(self, state: np.ndarray, y, r: float = 0.0) -> Step:
        """One sample."""
        u_q, nxt = self.fixed.evaluate(
            state, self.fixed.counts(y), self.fixed.encode_reference(float(r))
        )
        return Step(nxt, np.array([u_q * self.fixed.input_scale]), np.zeros(0))

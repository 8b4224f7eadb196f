"""Open-loop replay of the board's outputs through the vehicle's physics (pure, no I/O).

``flightmix sim --airframe AF --outputs-log LOG`` (the shell is :mod:`flightmix.cli._sim_replay`)
takes the outputs a board sent, row by row, and integrates the same vehicle model the
closed-loop simulator flies (:func:`flightmix.sim._physics.integrate`: rotors through the motor
model, servos, drag, battery, gravity, ground contact). There is no controller and no mixer.

Timing (zero-order hold). Row ``j`` of the log, at time ``t_j`` (s), drives the vehicle from
``t_j`` to ``t_{j+1}``; the last row only gives the state at its time (nothing says how long
it was held). Each hold interval is integrated in ``k = ceil((t_{j+1} - t_j) / max_step_s)``
equal classical RK4 steps, so the steps land exactly on every log time and are never longer
than ``max_step_s`` (:data:`STEP_S`, 1 ms: the closed-loop simulator's default of 2 RK4 steps
per 500 Hz cycle), whatever the log's rate.

Commands. ``raw`` holds the board's 14 output values on its 0..1 scale (``flightmix mix``'s
``raw_K``; a pulse width ``pwm_us`` is ``1000 + 1000 raw``): a motor's command is ``raw``
clipped to 0..1, a servo's ``2 raw - 1`` (-1..1).

Start and ground. The vehicle starts at rest, level, yaw 0, at the NED origin
``start_altitude_m`` up (``0``: on the ground, landed, as the closed-loop simulator starts; it
lifts off when the thrust exceeds the weight). A touchdown puts it on the ground as the
closed-loop simulator does (velocity and body rates set to zero) and is reported with its
speed; the replay goes on (an open-loop replay judges nothing: no crash rule stops it, apart
from a state that is no longer finite).

The trace has :func:`flightmix.sim.trace_columns` (``sim -o``'s format), one row per
log row: its time, the state at that time, the controller output ``u_0..u_9`` (NaN: there is
none), the 14 raw outputs of that row, the rotor speeds.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import SimError
from flightmix.jit import njit as _njit
from flightmix.model import Vehicle
from flightmix.model import _actuator_tables as tb
from flightmix.sim import _cycle as cy
from flightmix.sim import _physics as ph
from flightmix.sim._attitude import euler_into, tilt_rad
from flightmix.sim._vehicle import battery_volts, kernel_params

#: The longest RK4 step of the replay, s (1 kHz).
STEP_S = 1e-3
#: Board outputs.
N_OUTPUTS = 14


@dataclass(frozen=True)
class Touchdown:
    """The vehicle reached the ground at ``t_s`` (s, within the hold interval that ends at the
    log row of that time) with ``speed_m_s`` (m/s, downward)."""

    t_s: float
    speed_m_s: float


@dataclass(frozen=True)
class OpenLoopSummary:
    """What an open-loop replay did.

    Attributes
    ----------
    rows
        Log rows replayed (one trace row each).
    t_start_s, t_end_s
        Times of the first and the last row, s.
    steps
        RK4 steps taken; ``max_step_s`` the longest allowed (s), ``longest_step_s`` and
        ``shortest_step_s`` the ones taken (s; 0 with a single row).
    start_altitude_m
        Where it started, m up.
    final
        The state at the last row: ``position_m`` NED (m), ``velocity_m_s`` NED (m/s),
        ``euler_rad`` roll, pitch, yaw (rad), ``rates_rad_s`` p, q, r (rad/s),
        ``landed`` (bool).
    max_altitude_m, min_altitude_m, max_tilt_rad
        Over the trace rows (m, m, rad).
    touchdowns
        Each arrival on the ground (the first 100; ``n_touchdowns`` counts all).
    diverged_t_s
        The time at which the state stopped being finite (the replay stopped there), or None.
    """

    rows: int
    t_start_s: float
    t_end_s: float
    steps: int
    max_step_s: float
    longest_step_s: float
    shortest_step_s: float
    start_altitude_m: float
    final: dict[str, list[float] | bool]
    max_altitude_m: float
    min_altitude_m: float
    max_tilt_rad: float
    touchdowns: tuple[Touchdown, ...]
    n_touchdowns: int
    diverged_t_s: float | None = None

    def to_json(self) -> dict[str, object]:
        """A JSON-ready dict (stable keys, units in the names)."""
        return {
            "rows": self.rows,
            "t_start_s": self.t_start_s,
            "t_end_s": self.t_end_s,
            "integration": {
                "method": "RK4, zero-order hold of each log row",
                "max_step_s": self.max_step_s,
                "steps": self.steps,
                "longest_step_s": self.longest_step_s,
                "shortest_step_s": self.shortest_step_s,
            },
            "start_altitude_m": self.start_altitude_m,
            "final": self.final,
            "max_altitude_m": self.max_altitude_m,
            "min_altitude_m": self.min_altitude_m,
            "max_tilt_rad": self.max_tilt_rad,
            "touchdowns": [{"t_s": d.t_s, "speed_m_s": d.speed_m_s} for d in self.touchdowns],
            "n_touchdowns": self.n_touchdowns,
            "diverged_t_s": self.diverged_t_s,
        }


def _replay_rows(
    t: np.ndarray,
    raw: np.ndarray,
    first: int,
    x: np.ndarray,
    st: np.ndarray,
    rot: np.ndarray,
    surf: np.ndarray,
    par: np.ndarray,
    jmat: np.ndarray,
    jinv: np.ndarray,
    health: np.ndarray,
    max_step: float,
    trace: np.ndarray,
    touch: np.ndarray,
    steps: np.ndarray,
) -> int:
    """Integrate ``raw[j - 1]`` held from ``t[j - 1]`` to ``t[j]`` for each ``j >= 1`` and
    write the state at ``t[j]`` as trace row ``j - first`` (for ``j >= first``).

    ``touch[j - first]`` is the touchdown speed (m/s) in the interval ending at ``t[j]``, or -1.
    ``steps`` accumulates: [0] RK4 steps, [1] longest step, [2] shortest step (s). Returns -1,
    or the index ``j`` at which the state stopped being finite (rows up to ``j - first`` are
    written)."""
    n = rot.shape[0]
    m = surf.shape[0]
    cmd = np.zeros(max(n, 1))
    scmd = np.zeros(max(m, 1))
    for j in range(t.shape[0]):
        landed_before = st[ph.ST_LANDED] != 0.0
        if j > 0:
            for i in range(n):
                v = raw[j - 1, int(rot[i, tb.R_OUT])]
                cmd[i] = 0.0 if v < 0.0 else (1.0 if v > 1.0 else v)
            for k in range(m):
                scmd[k] = 2.0 * raw[j - 1, int(surf[k, tb.S_OUT])] - 1.0
            hold = t[j] - t[j - 1]
            count = math.ceil(hold / max_step * (1.0 - 1e-12))
            if count < 1:
                count = 1
            dt = hold / count
            st[ph.ST_IMPACT] = 0.0
            ph.integrate(x, st, cmd, scmd, rot, surf, par, jmat, jinv, health, count, dt)
            steps[0] += count
            if dt > steps[1]:
                steps[1] = dt
            if dt < steps[2]:
                steps[2] = dt
        if j < first:
            continue
        row = j - first
        landed = st[ph.ST_LANDED] != 0.0
        touch[row] = st[ph.ST_IMPACT] if (landed and not landed_before and j > 0) else -1.0
        trace[row, 0] = t[j]
        for c in range(13):
            trace[row, 1 + c] = x[c]
        euler_into(x, trace[row], 14)
        for c in range(10):
            trace[row, 17 + c] = np.nan
        for c in range(N_OUTPUTS):
            trace[row, 27 + c] = raw[j, c]
        for i in range(n):
            trace[row, cy.TRACE_FIXED + i] = x[ph.X_OMEGA + i]
        for c in range(x.shape[0]):
            if not math.isfinite(x[c]):
                return j
    return -1


if _njit is not None:
    _replay_rows = _njit(cache=True, error_model="numpy")(_replay_rows)


@dataclass
class OpenLoop:
    """An open-loop replay fed chunk by chunk (a log larger than memory in bounded memory).

    >>> import numpy as np
    >>> from flightmix.formats import load_airframe  # doctest: +SKIP
    >>> from flightmix.sim._vehicle import sim_vehicle   # doctest: +SKIP
    >>> run = OpenLoop(sim_vehicle(load_airframe("quad.yaml")), 10.0)  # doctest: +SKIP
    >>> rows = run.feed(t_s, raw)          # doctest: +SKIP
    >>> run.summary().final["position_m"]  # doctest: +SKIP

    Parameters
    ----------
    vehicle
        The physics (:func:`flightmix.sim.sim_vehicle`).
    start_altitude_m
        Start height, m (>= 0; 0 is on the ground).
    max_step_s
        Longest RK4 step, s.
    """

    vehicle: Vehicle
    start_altitude_m: float = 0.0
    max_step_s: float = STEP_S
    _x: NDArray[np.float64] = field(init=False, repr=False)
    _st: NDArray[np.float64] = field(init=False, repr=False)
    _par: NDArray[np.float64] = field(init=False, repr=False)
    _jmat: NDArray[np.float64] = field(init=False, repr=False)
    _jinv: NDArray[np.float64] = field(init=False, repr=False)
    _health: NDArray[np.float64] = field(init=False, repr=False)
    _steps: NDArray[np.float64] = field(init=False, repr=False)
    _last_t: float = field(init=False, default=math.nan)
    _last_raw: NDArray[np.float64] | None = field(init=False, default=None)
    _rows: int = field(init=False, default=0)
    _t0: float = field(init=False, default=math.nan)
    _alt: list[float] = field(init=False, default_factory=lambda: [-math.inf, math.inf])
    _tilt: float = field(init=False, default=0.0)
    _touch: list[Touchdown] = field(init=False, default_factory=list)
    _n_touch: int = field(init=False, default=0)
    _diverged: float | None = field(init=False, default=None)

    def __post_init__(self) -> None:
        h = float(self.start_altitude_m)
        if not (math.isfinite(h) and 0.0 <= h <= 1e5):
            raise SimError(f"start altitude: expected 0..100000 m, got {h:g}")
        step = float(self.max_step_s)
        if not (math.isfinite(step) and 1e-6 <= step <= 1.0):
            raise SimError(f"integration step: expected 1e-6..1 s, got {step:g}")
        veh = self.vehicle
        self._x = np.zeros(13 + veh.n_rotors + veh.n_surfaces)
        self._x[2] = -h
        self._x[6] = 1.0
        self._st = np.zeros(ph.N_STATUS)
        if h == 0.0:
            self._st[ph.ST_LANDED] = 1.0
        self._st[ph.ST_BATT_V] = battery_volts(veh)
        par = kernel_params(veh)
        par[ph.P_ALLOW_TILT] = 1.0
        par[ph.P_BOX_HALF] = math.inf
        par[ph.P_IMPACT] = math.inf
        self._par = par
        self._jmat = np.ascontiguousarray(veh.inertia_kg_m2, dtype=np.float64)
        self._jinv = np.ascontiguousarray(np.linalg.inv(self._jmat))
        self._health = np.ones(max(veh.n_rotors, 1))
        self._steps = np.array([0.0, 0.0, math.inf])

    @property
    def n_columns(self) -> int:
        """Columns of a trace row (:func:`flightmix.sim.trace_columns`)."""
        return cy.TRACE_FIXED + self.vehicle.n_rotors

    def feed(self, t_s: NDArray[np.float64], raw: NDArray[np.float64]) -> NDArray[np.float64]:
        """Replay the next rows: times ``t_s`` (n,) s, strictly increasing and after every
        row fed before; ``raw`` (n, 14) the board's outputs on its 0..1 scale. Returns their
        trace rows (n, :attr:`n_columns`); fewer if the state stopped being finite (then every
        later call returns no rows)."""
        t = np.ascontiguousarray(t_s, dtype=np.float64).reshape(-1)
        r = np.ascontiguousarray(raw, dtype=np.float64)
        if r.shape != (t.shape[0], N_OUTPUTS):
            raise SimError(f"outputs: expected ({t.shape[0]}, 14) values, got {r.shape}")
        if self._diverged is not None or t.shape[0] == 0:
            return np.zeros((0, self.n_columns))
        if not bool(np.isfinite(t).all()) or not bool(np.isfinite(r).all()):
            raise SimError("outputs: times and values must be finite numbers")
        prev = np.concatenate(([self._last_t], t)) if self._last_raw is not None else t
        if not bool((np.diff(prev) > 0.0).all()):
            raise SimError("outputs: t_s must increase from row to row")
        first = 0
        if self._last_raw is not None:
            t = prev
            r = np.concatenate((self._last_raw[None, :], r))
            first = 1
        else:
            self._t0 = float(t[0])
        n = t.shape[0] - first
        trace = np.zeros((n, self.n_columns))
        touch = np.full(n, -1.0)
        veh = self.vehicle
        bad = int(
            _replay_rows(
                t,
                r,
                first,
                self._x,
                self._st,
                veh.rotors,
                veh.surfaces,
                self._par,
                self._jmat,
                self._jinv,
                self._health,
                float(self.max_step_s),
                trace,
                touch,
                self._steps,
            )
        )
        if bad >= 0:
            self._diverged = float(t[bad])
            trace = trace[: bad - first + 1]
            touch = touch[: bad - first + 1]
        self._rows += trace.shape[0]
        self._last_t = float(t[-1])
        self._last_raw = r[-1].copy()
        if trace.shape[0]:
            alt = 0.0 - trace[:, 3]  # 0.0, not -0.0, on the ground
            self._alt[0] = max(self._alt[0], float(alt.max()))
            self._alt[1] = min(self._alt[1], float(alt.min()))
            self._tilt = max(self._tilt, float(tilt_rad(trace[:, 7:11]).max()))
            for k in np.flatnonzero(touch >= 0.0):
                self._n_touch += 1
                if len(self._touch) < 100:
                    self._touch.append(Touchdown(float(trace[k, 0]), float(touch[k])))
        return trace

    def summary(self) -> OpenLoopSummary:
        """What the replay did so far (:class:`OpenLoopSummary`)."""
        x = self._x
        euler = np.zeros(3)
        euler_into(x, euler, 0)
        steps = int(self._steps[0])
        return OpenLoopSummary(
            rows=self._rows,
            t_start_s=self._t0 if self._rows else math.nan,
            t_end_s=self._last_t if self._rows else math.nan,
            steps=steps,
            max_step_s=float(self.max_step_s),
            longest_step_s=float(self._steps[1]),
            shortest_step_s=float(self._steps[2]) if steps else 0.0,
            start_altitude_m=float(self.start_altitude_m),
            final={
                "position_m": [float(v) for v in x[0:3]],
                "velocity_m_s": [float(v) for v in x[3:6]],
                "euler_rad": [float(v) for v in euler],
                "rates_rad_s": [float(v) for v in x[10:13]],
                "landed": bool(self._st[ph.ST_LANDED] != 0.0),
            },
            max_altitude_m=self._alt[0] if self._rows else math.nan,
            min_altitude_m=self._alt[1] if self._rows else math.nan,
            max_tilt_rad=self._tilt,
            touchdowns=tuple(self._touch),
            n_touchdowns=self._n_touch,
            diverged_t_s=self._diverged,
        )


def raw_from_pwm(pwm_us: NDArray[np.float64]) -> NDArray[np.float64]:
    """Pulse widths (us) on the board's 0..1 output scale: ``(pwm - 1000) / 1000``.

    >>> raw_from_pwm(np.array([1000.0, 1480.0, 2000.0])).tolist()
    [0.0, 0.48, 1.0]
    """
    out: NDArray[np.float64] = (np.asarray(pwm_us, dtype=np.float64) - 1000.0) / 1000.0
    return out


def replay_outputs(
    vehicle: Vehicle,
    chunks: Iterable[tuple[NDArray[np.float64], NDArray[np.float64]]],
    *,
    start_altitude_m: float = 0.0,
    max_step_s: float = STEP_S,
) -> tuple[NDArray[np.float64], OpenLoopSummary]:
    """The whole trace and the summary of ``(t_s, raw)`` chunks (see :class:`OpenLoop`)."""
    run = OpenLoop(vehicle, start_altitude_m, max_step_s)
    parts = [run.feed(t, raw) for t, raw in chunks]
    trace = np.concatenate(parts) if parts else np.zeros((0, run.n_columns))
    return trace, run.summary()

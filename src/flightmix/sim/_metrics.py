"""Flight metrics from a simulated trace (pure functions on arrays).

- ``max_tilt_rad``: the largest angle between the body z axis and the vertical.
- ``attitude_error_rms_rad`` / ``attitude_error_max_rad``: roll and pitch minus their offboard
  angle set-points, over airborne cycles where angles were commanded (``None`` if none).
- ``steps``: for each ``step`` marker, the 10-90 % ``rise_time_s`` (``None`` if the response
  never reaches 90 %), the ``overshoot`` (fraction of the step, >= 0) and the ``final`` value
  (mean of the last 0.5 s).
- ``saturation_fraction``: the fraction of armed cycles in which any motor output sits at its
  floor (0, or MOTOR_IDLE_THR with ARM_SPIN_MOTORS) or at 1.
- ``motor_min`` / ``motor_max``: per motor output (raw, 0..1) over armed cycles, in airframe
  rotor order (``None`` when never armed).
- ``hover_throttle``: the mean motor output over airborne, level (tilt < 0.05 rad), steady
  (|vz| < 0.1 m/s) armed cycles; ``None`` if there are none.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.sim._attitude import tilt_rad
from flightmix.sim._scenario import Event

_SIGNAL_COLUMN = {
    "roll": ("euler_rad", 0),
    "pitch": ("euler_rad", 1),
    "yaw_rate": ("rates_rad_s", 2),
}


def step_response(
    t: NDArray[np.float64], y: NDArray[np.float64], t_step: float, target: float
) -> dict[str, float | None]:
    """Rise time (10 to 90 %), overshoot (fraction of the step) and final value of the
    response ``y(t)`` to a step to ``target`` at ``t_step``.

    >>> t = np.linspace(0, 5, 501)
    >>> y = np.where(t < 1, 0.0, 1 - np.exp(-(t - 1) / 0.2))
    >>> r = step_response(t, y, 1.0, 1.0)
    >>> round(r["rise_time_s"], 2), r["overshoot"] < 1e-9
    (0.44, True)
    """
    after = t >= t_step - 1e-12
    if not after.any():
        return {"rise_time_s": None, "overshoot": None, "final": None}
    ta, ya = t[after], y[after]
    y0 = float(ya[0])
    size = target - y0
    final = float(np.mean(ya[ta >= ta[-1] - 0.5]))
    if size == 0.0:
        return {"rise_time_s": None, "overshoot": None, "final": final}
    frac = (ya - y0) / size
    i10 = np.argmax(frac >= 0.1) if (frac >= 0.1).any() else None
    i90 = np.argmax(frac >= 0.9) if (frac >= 0.9).any() else None
    rise = None if i10 is None or i90 is None else float(ta[i90] - ta[i10])
    overshoot = max(0.0, float(frac.max()) - 1.0)
    return {"rise_time_s": rise, "overshoot": overshoot, "final": final}


def _clean(x: float) -> float | None:
    return None if not math.isfinite(x) else float(x)


def flight_metrics(
    arrays: Mapping[str, NDArray[Any]],
    *,
    motor_outputs: Sequence[int],
    idle: float,
    steps: Sequence[Event],
    rate_hz: float,
) -> dict[str, Any]:
    """The metrics of one flight (see the module docstring). ``arrays`` has the
    :class:`~flightmix.sim.SimResult` trace arrays; ``idle`` is the motor floor."""
    t = arrays["t_s"]
    quat = arrays["quaternion"]
    tilt = tilt_rad(quat)
    armed = arrays["armed"]
    airborne = arrays["position_m"][:, 2] < -0.05
    sp = arrays["setpoint"]
    eul = arrays["euler_rad"]
    angle_rows = airborne & np.isfinite(sp[:, 0])
    if angle_rows.any():
        err = np.concatenate(
            [eul[angle_rows, 0] - sp[angle_rows, 0], eul[angle_rows, 1] - sp[angle_rows, 1]]
        )
        att_rms: float | None = float(np.sqrt(np.mean(err**2)))
        att_max: float | None = float(np.abs(err).max())
    else:
        att_rms = att_max = None
    motors = arrays["raw"][:, list(motor_outputs)] if motor_outputs else np.zeros((len(t), 0))
    on = motors[armed]
    floor = max(idle, 0.0)
    if on.size:
        sat = (on <= floor + 1e-6) | (on >= 1.0 - 1e-6)
        saturation = float(np.mean(sat.any(axis=1)))
        mmin: list[float] | None = [float(v) for v in on.min(axis=0)]
        mmax: list[float] | None = [float(v) for v in on.max(axis=0)]
    else:
        saturation, mmin, mmax = 0.0, None, None
    steady = armed & airborne & (tilt < 0.05) & (np.abs(arrays["velocity_m_s"][:, 2]) < 0.1)
    hover = float(motors[steady].mean()) if steady.any() and motors.size else None
    step_out = []
    for e in steps:
        signal = str(e.data["signal"])
        name, col = _SIGNAL_COLUMN[signal]
        resp = step_response(t, arrays[name][:, col], e.t_s, float(e.data["target"]))
        step_out.append({"signal": signal, "t_s": e.t_s, "target": float(e.data["target"]), **resp})
    return {
        "max_tilt_rad": float(tilt.max()) if tilt.size else 0.0,
        "attitude_error_rms_rad": att_rms,
        "attitude_error_max_rad": att_max,
        "steps": step_out,
        "saturation_fraction": saturation,
        "motor_min": mmin,
        "motor_max": mmax,
        "hover_throttle": None if hover is None else _clean(hover),
        "max_altitude_m": float(-arrays["position_m"][:, 2].min()) if t.size else 0.0,
        "control_rate_hz": rate_hz,
    }

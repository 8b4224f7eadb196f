"""Thrust-curve models of the autopilots, and fits of one to another over the throttle range.

Each model maps a normalised motor command ``u`` in [0, 1] to the fraction of full thrust:

- ROSflight (the firmware's motor model, :mod:`flightmix.design._maths`): the command is the
  voltage fraction, ``V = u V_max``; the rotor speed solves ``V = a Omega^2 + b Omega + c``;
  thrust ``kT Omega^2``, divided by its value at ``u = 1``.
- PX4 ``THR_MDL_FAC`` = f: ``thrust = (1 - f) u + f u^2`` (PX4 parameter reference:
  "rel_thrust = factor * rel_signal^2 + (1 - factor) * rel_signal").
- ArduPilot ``MOT_THST_EXPO`` = e with ``MOT_SPIN_MIN``/``MOT_SPIN_MAX``: the output between
  spin-min and spin-max is ``t = (u - spin_min) / (spin_max - spin_min)`` and
  ``thrust = (1 - e) t + e t^2`` (``AP_MotorsMulticopter::thrust_to_actuator`` inverts this);
  no thrust below spin-min, full above spin-max.
- Betaflight ``thrust_linear`` = TL percent: the firmware pre-distorts its mixer output ``y``
  into the motor command ``u = y (1 + k (1 - y)^2)``, ``k = TL / 100`` (``pid.c``,
  ``pidApplyThrustLinearization``), which is exact for a motor whose thrust is the inverse of
  that curve; the model's thrust at ``u`` is that inverse.

:func:`fit` finds the target parameter that minimises the RMS difference of thrust fractions on
201 points of ``u`` in [0, 1], and reports the RMS and largest difference.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import FormatError

__all__ = ["Fit", "fit", "fit_command", "model_curve"]

Curve = Callable[[NDArray[np.float64]], NDArray[np.float64]]
_U = np.linspace(0.0, 1.0, 201)
_BOUNDS = {"px4": (0.0, 1.0), "ardupilot": (-1.0, 1.0), "betaflight": (0.0, 150.0)}
_NAMES = {"px4": "THR_MDL_FAC", "ardupilot": "MOT_THST_EXPO", "betaflight": "thrust_linear"}


def px4_curve(factor: float) -> Curve:
    """PX4's thrust fraction at command u for ``THR_MDL_FAC = factor``."""
    return lambda u: (1.0 - factor) * u + factor * u * u


def ardupilot_curve(expo: float, spin_min: float = 0.15, spin_max: float = 0.95) -> Curve:
    """ArduPilot's thrust fraction at command u for ``MOT_THST_EXPO = expo``."""

    def curve(u: NDArray[np.float64]) -> NDArray[np.float64]:
        t = np.clip((u - spin_min) / (spin_max - spin_min), 0.0, 1.0)
        return np.asarray((1.0 - expo) * t + expo * t * t, dtype=np.float64)

    return curve


def betaflight_curve(thrust_linear: float) -> Curve:
    """The thrust fraction Betaflight's ``thrust_linear`` (percent) assumes at command u: the
    inverse of ``u = y (1 + k (1 - y)^2)``."""
    k = thrust_linear / 100.0
    ys = np.linspace(0.0, 1.0, 2001)
    us = ys * (1.0 + k * (1.0 - ys) ** 2)
    if np.any(np.diff(us) <= 0.0):
        raise FormatError(
            f"betaflight:{thrust_linear:g}: thrust_linear this large folds the "
            "curve back (not monotonic)"
        )
    return lambda u: np.interp(u, us, ys)


def rosflight_curve(path: str) -> Curve:
    """The firmware motor model's thrust fraction, from an airframe file or a parameter file."""
    from flightmix.formats._convert import read_as
    from flightmix.model import RotorModel
    from flightmix.textio import read_text

    source, text = read_text(path, FormatError)
    fmt, read = read_as(text, source)
    if fmt == "rosflight":
        from flightmix.params import loads_params

        p = loads_params(text, source)
        rotor, volts = RotorModel.from_params(p), p.float_value("BATT_VOLT_MAX")
    else:
        af = read.airframe.checked()
        rotor, volts = RotorModel.of(af.propeller, af.motor, af.air_density), af.battery_max_v
    full = rotor.omega(volts) ** 2

    def curve(u: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.array([rotor.omega(float(x) * volts) ** 2 / full for x in u])

    return curve


def model_curve(spec: str) -> tuple[str, Curve]:
    """A curve from ``px4:F``, ``ardupilot:E[,MIN,MAX]``, ``betaflight:TL`` or a file."""
    name, _, value = spec.partition(":")
    if name in _NAMES and value:
        try:
            numbers = [float(v) for v in value.split(",")]
        except ValueError:
            raise FormatError(f"--thrust-curve {spec}: expected numbers after '{name}:'") from None
        if not all(math.isfinite(v) for v in numbers):
            raise FormatError(f"--thrust-curve {spec}: expected finite numbers")
        if name == "ardupilot":
            if len(numbers) not in (1, 3):
                raise FormatError(
                    f"--thrust-curve {spec}: expected ardupilot:EXPO or "
                    "ardupilot:EXPO,SPIN_MIN,SPIN_MAX"
                )
            if len(numbers) == 3 and not 0.0 <= numbers[1] < numbers[2] <= 1.0:
                raise FormatError(f"--thrust-curve {spec}: expected 0 <= SPIN_MIN < SPIN_MAX <= 1")
            return name, ardupilot_curve(*numbers)
        if len(numbers) != 1:
            raise FormatError(f"--thrust-curve {spec}: expected one number after '{name}:'")
        lo, hi = _BOUNDS[name]
        if not lo <= numbers[0] <= hi:
            raise FormatError(f"--thrust-curve {spec}: {_NAMES[name]} must be {lo:g}..{hi:g}")
        return name, px4_curve(numbers[0]) if name == "px4" else betaflight_curve(numbers[0])
    return "rosflight", rosflight_curve(spec)


@dataclass(frozen=True)
class Fit:
    """A fitted parameter of ``target`` (``name = value``) and the fit error in thrust
    fraction: RMS and largest over u in [0, 1]. ``at_limit`` is ``"upper end"`` or
    ``"lower end"`` when the fit stopped at the end of the format's range and the model just
    beyond it would fit better (e.g. Betaflight's ``thrust_linear = 150``), else ``None``."""

    target: str
    name: str
    value: float
    rms_error: float
    max_error: float
    at_limit: str | None = None


def fit(source: Curve, target: str, spin_min: float = 0.15, spin_max: float = 0.95) -> Fit:
    """Fit the ``target`` model (``px4``, ``ardupilot``, ``betaflight``) to ``source``."""
    if target not in _BOUNDS:
        raise FormatError(f"--to {target}: thrust curves convert to px4, ardupilot or betaflight")
    want = source(_U)

    def model(p: float) -> Curve:
        if target == "px4":
            return px4_curve(p)
        if target == "ardupilot":
            return ardupilot_curve(p, spin_min, spin_max)
        return betaflight_curve(p)

    def cost(p: float) -> float:
        try:
            return float(np.sqrt(np.mean((model(p)(_U) - want) ** 2)))
        except FormatError:
            return math.inf

    lo, hi = _BOUNDS[target]
    p = _minimise(cost, lo, hi)
    diff = np.abs(model(p)(_U) - want)
    rms = float(np.sqrt(np.mean(diff**2)))
    limit = None
    step = 1e-3 * (hi - lo)
    for end, bound, beyond in (("upper end", hi, hi + step), ("lower end", lo, lo - step)):
        if abs(p - bound) <= 1e-6 * (hi - lo) and cost(beyond) < rms:
            limit = end
    return Fit(target, _NAMES[target], p, rms, float(diff.max()), limit)


def _minimise(cost: Callable[[float], float], lo: float, hi: float) -> float:
    """The argument in [lo, hi] that minimises ``cost``: the best of 101 grid points, refined by
    golden-section search between its neighbours (to 1e-9 of the range)."""
    grid = np.linspace(lo, hi, 101)
    values = [cost(float(x)) for x in grid]
    k = int(np.argmin(values))
    a, b = float(grid[max(k - 1, 0)]), float(grid[min(k + 1, len(grid) - 1)])
    g = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = cost(c), cost(d)
    while b - a > 1e-9 * (hi - lo):
        if fc <= fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = cost(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = cost(d)
    best = (a + b) / 2.0
    return best if cost(best) <= values[k] else float(grid[k])


def fit_command(
    spec: str, target: str | None, spin_min: float | None, spin_max: float | None
) -> dict[str, Any]:
    """What ``flightmix convert --thrust-curve SPEC --to TARGET`` prints (``text`` for humans,
    the rest for ``--json``)."""
    if target is None:
        raise FormatError(
            "--thrust-curve: name the target model with --to (px4, ardupilot, betaflight)"
        )
    kind, curve = model_curve(spec)
    smin = 0.15 if spin_min is None else spin_min
    smax = 0.95 if spin_max is None else spin_max
    if not 0.0 <= smin < smax <= 1.0:
        raise FormatError("--spin-min/--spin-max: expected 0 <= MIN < MAX <= 1")
    result = fit(curve, target, smin, smax)
    shown = f"{result.value:.0f}" if target == "betaflight" else f"{result.value:.4f}"
    extra = f" (MOT_SPIN_MIN {smin:g}, MOT_SPIN_MAX {smax:g})" if target == "ardupilot" else ""
    text = (
        f"{spec} ({kind}) -> {target}: {result.name} = {shown}{extra}; fit error in thrust "
        f"fraction: RMS {result.rms_error:.4f}, max {result.max_error:.4f}"
    )
    limit = result.at_limit
    if limit is not None:
        lo, hi = _BOUNDS[target]
        text += (
            f"; the fit ends at the {limit} of {result.name}'s range {lo:g}..{hi:g}: the "
            f"curve wants a value {target} does not take, so its error is larger than the "
            "model's best"
        )
    return {
        "source": spec,
        "source_model": kind,
        "to": target,
        "parameter": result.name,
        "value": result.value,
        "spin_min": smin if target == "ardupilot" else None,
        "spin_max": smax if target == "ardupilot" else None,
        "rms_error": result.rms_error,
        "max_error": result.max_error,
        "at_limit": limit,
        "text": text,
    }

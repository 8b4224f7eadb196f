"""A designed custom mixer, redone: the max-authority right inverse, failed motors, yaw given up.

:func:`redesign` takes the parameters ``flightmix design`` made (a custom mixer, physical or
normalised), reads the vehicle back from them (:func:`flightmix.analysis._allocation.
vehicle_of_source`: the effectiveness in the mixer's own units and the motors' real bounds) and
replaces the motor columns of the ``Fz, Qx, Qy, Qz`` rows of the matrix by another inverse
(:mod:`flightmix.analysis._inverse`). Everything else in the file is kept.

:func:`failed_airframe` is an airframe without its failed rotors, for the designs of
:mod:`flightmix.design._degraded` (what ``flightmix design --failed`` makes) and the checks of
:mod:`flightmix.check._declared` (``flightmix check --failed``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from flightmix.analysis._attainable import acai, torque_slice, zonotope_halfspaces
from flightmix.analysis._inverse import degraded_inverse, linear_volume, max_authority_inverse
from flightmix.errors import AllocationError, AuthorityError
from flightmix.model import thrust_torque_rows
from flightmix.params import ParamSet

if TYPE_CHECKING:  # pragma: no cover
    from flightmix.model import Airframe

#: The axes ``--give-up`` can name (the reduced-attitude mixer keeps thrust, roll and pitch).
GIVE_UP_CHOICES: tuple[str, ...] = ("Qz",)


@dataclass(frozen=True, eq=False)
class Redesign:
    """The new parameters and what changed (``notes``: lines for the report; ``loud``: what
    the user must not miss, for stderr)."""

    params: ParamSet
    notes: tuple[str, ...]
    loud: tuple[str, ...] = ()
    data: dict[str, Any] = field(default_factory=dict)


def redesign(
    params: ParamSet,
    *,
    inverse: str = "pinv",
    failed: Sequence[int] = (),
    give_up: Sequence[str] = (),
    fz: float | None = None,
    prefix: str = "PRI",
) -> Redesign:
    """Replace the designed mixer's motor inverse (see the module docstring).

    Parameters
    ----------
    params
        A design's parameters (``PRIMARY_MIXER = 11``).
    inverse
        ``"pinv"`` (the pseudo-inverse) or ``"max-authority"``.
    failed
        Board outputs of failed motors (their columns become 0).
    give_up
        Axes to stop controlling (``("Qz",)``).
    fz
        The hover collective for ``max-authority`` and the verdict (default: the vehicle's).
    prefix
        ``PRI`` or ``SEC``: which matrix to write.

    Raises
    ------
    AuthorityError
        Not a multirotor, a failed output that is not a motor, an unknown inverse, or the
        survivors cannot control the axes kept.
    """
    from flightmix.analysis._allocation import collective_for, vehicle_of_params

    if inverse not in ("pinv", "max-authority"):
        raise AuthorityError(f"--inverse: expected pinv or max-authority, got {inverse!r}")
    vehicle = vehicle_of_params(params, name="design")
    w4_all = thrust_torque_rows(vehicle.motor_effectiveness)
    survivors = _survivors(vehicle.motor_columns, w4_all, vehicle.motor_bounds(), failed)
    hover = collective_for(vehicle) if fz is None else fz
    at = f"{hover:.4g} N" if vehicle.force_units == "N" else f"{hover:.4g} (normalised)"
    notes: list[str] = []
    loud: list[str] = []
    w4, lo, hi = survivors.w4, survivors.lo, survivors.hi
    try:
        mixer = degraded_inverse(w4, lo, hi, give_up=give_up)
    except AllocationError as exc:
        raise AuthorityError(str(exc)) from None
    data: dict[str, Any] = {"inverse": inverse, "failed": list(failed), "give_up": list(give_up)}
    if failed:
        notes.append(f"mixer for the remaining motors: outputs {', '.join(map(str, failed))} "
                     "failed (columns 0, output type AUX)")  # fmt: skip
    if give_up:
        loud.append(
            f"REDUCED-ATTITUDE MIXER: {', '.join(give_up)} is NOT controlled; the vehicle keeps "
            "thrust, roll and pitch and will spin. Land as soon as possible."
        )
    if inverse == "max-authority":
        if give_up:
            raise AuthorityError("--inverse max-authority needs full control (no --give-up)")
        res = max_authority_inverse(w4, lo, hi, hover)
        mixer = res.mixer
        notes.append(
            f"max-authority inverse at Fz = {at}: delivers exactly "
            f"{100 * res.fraction:.1f} % of the attainable torque set (pseudo-inverse "
            f"{100 * res.pinv_fraction:.1f} %, gain x{res.gain:.3f})"
        )
        data.update(fraction=res.fraction, pinv_fraction=res.pinv_fraction, gain=res.gain)
    verdict = _verdict(survivors, mixer, hover, at, give_up)
    data.update(verdict.data)
    loud.extend(verdict.loud)
    if verdict.fraction_note and inverse != "max-authority":  # its note said so already
        notes.append(verdict.fraction_note)
    values = _mixer_values(mixer, survivors.columns, failed, prefix)
    return Redesign(params.updated(values), tuple(notes), tuple(loud), data)


@dataclass(frozen=True, eq=False)
class _Survivors:
    """The motors after the failures.

    Attributes
    ----------
    columns
        The motors' board outputs, in the order of the effectiveness columns.
    w4
        The ``Fz, Qx, Qy, Qz`` rows of the motors' effectiveness, (4, n).
    lo, hi
        The motors' command bounds, (n,); 0 and 0 for a failed one.
    """

    columns: list[int]
    w4: NDArray[np.float64]
    lo: NDArray[np.float64]
    hi: NDArray[np.float64]


def _survivors(
    columns: Sequence[int],
    w4: NDArray[np.float64],
    bounds: tuple[NDArray[np.float64], NDArray[np.float64]],
    failed: Sequence[int],
) -> _Survivors:
    """The motors on ``columns`` (their ``Fz, Qx, Qy, Qz`` rows ``w4`` and ``bounds``) with the
    ``failed`` outputs' bounds closed.

    Raises
    ------
    AuthorityError
        A failed output that is not a motor.
    """
    cols = list(columns)
    for f in failed:
        if f not in cols:
            raise AuthorityError(f"--failed {f}: not a motor output (motors on {cols})")
    idx = [cols.index(f) for f in failed]
    lo, hi = (bound.copy() for bound in bounds)
    lo[idx] = 0.0
    hi[idx] = 0.0
    return _Survivors(cols, w4, lo, hi)


@dataclass(frozen=True, eq=False)
class _Verdict:
    """Whether the survivors can hold the axes kept, and what of the attainable set the mixer
    delivers: ``data`` (``acai``, ``fraction``), ``loud`` lines, and the fraction's note."""

    data: dict[str, Any]
    loud: tuple[str, ...]
    fraction_note: str | None


def _verdict(
    survivors: _Survivors,
    mixer: NDArray[np.float64],
    hover: float,
    at: str,
    give_up: Sequence[str],
) -> _Verdict:
    """The ACAI of the axes kept at the collective ``hover`` and, with full control, the
    fraction of the attainable torques at ``hover`` (``at``: the collective in prose) that
    ``mixer`` delivers exactly."""
    w4, lo, hi = survivors.w4, survivors.lo, survivors.hi
    live = hi - lo > 0
    keep = [k for k, n in enumerate(("Fz", "Qx", "Qy", "Qz")) if n not in give_up]
    hov = np.array([hover, 0.0, 0.0, 0.0])
    index = acai(w4[keep][:, live], lo[live], hi[live], hov[keep])
    data: dict[str, Any] = {"acai": index}
    if index <= 0:
        loud = (
            f"at Fz = {at} the remaining motors cannot hold "
            + ", ".join(("Fz", "Qx", "Qy", "Qz")[k] for k in keep)
            + f" with margin (ACAI {index:.3g} <= 0): not controllable"
            + ("" if give_up else "; consider --give-up Qz")
        )
        return _Verdict(data, (loud,), None)
    note = None
    h = zonotope_halfspaces(w4[:, live], lo[live], hi[live]) if not give_up else None
    if h is not None and h.a.shape[0]:
        total = torque_slice(h, hover).volume
        if total > 0:
            frac = linear_volume(mixer, lo, hi, hover) / total
            data["fraction"] = frac
            note = f"delivers exactly {100 * frac:.1f} % of the attainable torques at Fz = {at}"
    return _Verdict(data, (), note)


def _mixer_values(
    mixer: NDArray[np.float64], columns: Sequence[int], failed: Sequence[int], prefix: str
) -> dict[str, object]:
    """The parameters that write ``mixer`` (n, 4) into the ``prefix`` matrix's ``Fz, Qx, Qy,
    Qz`` columns, with the failed outputs made AUX and NUM_MOTORS the motors left."""
    values: dict[str, object] = {}
    for a in range(4):
        for j, b in enumerate(columns):
            values[f"{prefix}_MIXER_{a + 2}_{b}"] = float(mixer[j, a])
    for b in failed:  # a stopped motor is no longer driven: AUX, so nothing mixes into it
        values[f"PRI_MIXER_OUT_{b}"] = 0
    if failed:  # the firmware's newtons-per-throttle uses NUM_MOTORS
        values["NUM_MOTORS"] = len(columns) - len(failed)
    return values


def rotor_text(label: str, output: int) -> str:
    """A rotor in prose: ``rotor0 (out 0)``.

    >>> rotor_text("front_right", 2)
    'front_right (out 2)'
    """
    return f"{label} (out {output})"


def failed_airframe(
    airframe: Airframe, failed: Sequence[int], give_up: Sequence[str] = ()
) -> Airframe:
    """``airframe`` without the rotors on the board outputs ``failed``.

    Each rotor left keeps its label (its name, or ``rotor{i}`` with ``i`` its index in
    ``airframe``, so that reports name the same rotor as before), and the ``give_up`` axes may
    stay uncontrolled (``allow_uncontrolled``).

    Raises
    ------
    AuthorityError
        An output without a rotor, an axis that cannot be given up, or no rotor left.
    """
    outputs = [r.output for r in airframe.rotors]
    for f in failed:
        if f not in outputs:
            raise AuthorityError(
                f"--failed {f}: no rotor on output {f} (rotors on outputs "
                f"{', '.join(map(str, outputs)) or 'none'})"
            )
    for axis in give_up:
        if axis not in GIVE_UP_CHOICES:
            raise AuthorityError(
                f"--give-up: expected one of {', '.join(GIVE_UP_CHOICES)}, got {axis!r}"
            )
    labels = airframe.actuator_labels()
    rotors = tuple(
        replace(r, name=labels[i]) for i, r in enumerate(airframe.rotors) if r.output not in failed
    )
    if not rotors:
        raise AuthorityError("--failed: that is every rotor; nothing is left to fly with")
    allow = tuple(dict.fromkeys([*airframe.allow_uncontrolled, *give_up]))
    return replace(airframe, rotors=rotors, allow_uncontrolled=allow)

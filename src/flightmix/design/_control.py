"""The mixer matrix of an airframe: its effectiveness inverted, and whether that controls it.

:func:`mixer_matrix` scales the effectiveness matrix B of an airframe to its actuators' full
ranges, normalises its rows, inverts it (:func:`flightmix.design._maths.truncated_pinv`), and
refuses an airframe whose torques, or whose forces with rotors, it cannot control
(:func:`require_control`, which says why); :func:`flight_mode` is where the RC throttle goes.
See :mod:`flightmix.design._maths` for the mathematics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flightmix.design import _maths as maths
from flightmix.design._maths import Controllability
from flightmix.model import AXIS_NAMES, Airframe, AirframeError, effectiveness
from flightmix.model import WRENCH_AXES as AXES

__all__ = ["MixerMatrix", "flight_mode", "mixer_matrix", "require_control"]


@dataclass(frozen=True, eq=False)
class MixerMatrix:
    """The inverted effectiveness of an airframe (:func:`mixer_matrix`).

    Attributes
    ----------
    effectiveness
        Physical effectiveness matrix B, (6, n), rotors then surfaces.
    full_scale
        s (n,): Omega_max^2 (rad^2/s^2) per rotor, 1 per servo.
    units
        U (6,): N or N m per unit of normalised command.
    normalised_effectiveness
        ``diag(1/U) B diag(s)``, (6, n).
    normalised, physical
        The mixer (n, 6), actuator x wrench input: throttle fraction per unit command
        (normalised), or Omega^2 or deflection per N / N m (physical).
    controllability
        Rank, condition numbers, controlled and uncontrolled axes, identity check.
    """

    effectiveness: NDArray[np.float64]
    full_scale: NDArray[np.float64]
    units: NDArray[np.float64]
    normalised_effectiveness: NDArray[np.float64]
    normalised: NDArray[np.float64]
    physical: NDArray[np.float64]
    controllability: Controllability


def mixer_matrix(af: Airframe) -> MixerMatrix:
    """The mixer of the checked airframe ``af`` in both forms, with its controllability.

    Raises
    ------
    AirframeError
        A torque axis not in ``allow_uncontrolled`` is out of reach, or the airframe has rotors
        but no force it can command on its own (:func:`require_control`).
    """
    n_rotors = len(af.rotors)
    props = [af.rotor_propeller(i) for i in range(n_rotors)]
    motors = [af.rotor_motor(i) for i in range(n_rotors)]
    b = effectiveness(af)
    s = maths.full_scale(props, motors, af.air_density, af.battery_max_v, len(af.surfaces))
    b_full = b * s[None, :]
    units = maths.normalising_units(b_full)
    norm = b_full / units[:, None]
    m_norm, _ = maths.truncated_pinv(norm)
    ctrl = maths.analyse(norm, maths.clean(m_norm), b)
    m_norm = maths.clean(m_norm, ctrl.uncontrolled)
    require_control(af, ctrl, norm, m_norm)
    m_phys = s[:, None] * m_norm / units[None, :]
    return MixerMatrix(b, s, units, norm, m_norm, m_phys, ctrl)


def require_control(
    af: Airframe, ctrl: Controllability, norm: NDArray[np.float64], m_norm: NDArray[np.float64]
) -> None:
    """Raise :class:`AirframeError` unless the torques and at least one force are controlled."""
    missing = [a for a in AXES[3:] if a not in ctrl.controlled and a not in af.allow_uncontrolled]
    # Rotors are there to push: an airframe with rotors must command at least one force on its
    # own. (A servo-only airframe, a glider, commands torques only.)
    no_force = bool(af.rotors) and not any(a in ctrl.controlled for a in AXES[:3])
    if not missing and not no_force:
        return
    projection = norm @ m_norm
    hint = ""
    if missing and not no_force:
        hint = f"; if that is intended, add allow_uncontrolled: [{', '.join(missing)}]"
    reasons: list[str] = []
    path = "rotors" if af.rotors else "surfaces"
    spins = {r.spin for r in af.rotors}
    surface_yaw = any(s.torque_per_unit[2] != 0.0 for s in af.surfaces)
    if "Qz" in missing and len(af.rotors) > 1 and len(spins) == 1 and not surface_yaw:
        spin = next(iter(spins))
        other = "CW" if spin == "CCW" else "CCW"
        reasons.append(
            f"every rotor spins {spin} (seen from above), so nothing balances their drag "
            f"torques: no yaw (Qz) control apart from thrust; make about half of them {other}"
        )
        missing.remove("Qz")
        path = "rotors[*].spin"
    if len(af.rotors) >= 2 and any(a in missing for a in ("Qx", "Qy")) and _collinear(af):
        lost = [ax for ax in ("Qx", "Qy") if ax in missing]
        reasons.append(
            "all rotors lie on one line, so the airframe cannot "
            + " or ".join({"Qx": "roll (Qx)", "Qy": "pitch (Qy)"}[ax] for ax in lost)
            + " about it"
        )
        for ax in lost:
            missing.remove(ax)
        path = "rotors[*].position_m"
    for a in missing:
        k = AXES.index(a)
        partners = [
            AXES[j] for j in range(6) if j != k and abs(projection[k, j]) > maths.UNCONTROLLED_BELOW
        ]
        how = f" (it only moves together with {', '.join(partners)})" if partners else ""
        reasons.append(f"no actuator controls {a} ({AXIS_NAMES[k]}){how}")
    if no_force:
        tied = []
        for a in AXES[:3]:
            if a in ctrl.coupled:
                k = AXES.index(a)
                partners = [
                    AXES[j]
                    for j in range(6)
                    if j != k and abs(projection[k, j]) > maths.UNCONTROLLED_BELOW
                ]
                tied.append(f"{a} only moves together with {', '.join(partners)}")
        reasons.append(
            "no force can be commanded on its own (" + "; ".join(tied) + ")"
            if tied
            else "no actuator gives any force (no thrust)"
        )
    raise AirframeError(f"{af.where(path)}: cannot be controlled: {'; '.join(reasons)}{hint}")


def _collinear(af: Airframe) -> bool:
    p = np.array([r.position_m for r in af.rotors], dtype=np.float64)
    d = p - p[0]
    scale = float(np.abs(p).max()) or 1.0
    return bool(np.linalg.matrix_rank(d, tol=1e-9 * scale) <= 1)


def flight_mode(ctrl: Controllability, normalised: bool) -> tuple[int, int]:
    """(FIXED_WING, RC_F_AXIS) for the design: throttle on Fz when the airframe lifts itself,
    else on Fx; the firmware's fixed-wing path only for a normalised design without lift."""
    lifts = "Fz" in ctrl.controlled
    if lifts:
        axis = 2
    elif "Fx" in ctrl.controlled:
        axis = 0
    elif "Fy" in ctrl.controlled:
        axis = 1
    else:
        axis = 2
    return (1 if normalised and not lifts else 0), axis

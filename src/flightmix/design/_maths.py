"""The mathematics of a custom mixer: motor model, normalisation, controllability, inverse.

Everything here works on plain arrays; :mod:`flightmix.design._design` puts it together.

Notation (``docs/firmware/mixer.md`` section 10). ``B`` is the 6 x n effectiveness
matrix of an airframe (:func:`flightmix.model._effectiveness`): row ``k`` is the wrench
component ``Fx, Fy, Fz`` (N) or ``Qx, Qy, Qz`` (N m), column ``j`` an actuator, per unit of that
actuator's command (Omega^2 in rad^2/s^2 for a rotor, one unit of deflection for a servo).

- ``s`` (n,): the *full scale* of each actuator command: ``Omega_max^2`` for a rotor (its speed at
  full battery voltage), 1 for a servo. ``B diag(s)`` is the wrench per unit of full-range command
  (throttle-fraction units: 1 = full thrust of a rotor, full deflection of a servo).
- ``U`` (6,): the normalising unit of each wrench axis, chosen so that the canned tables come out
  (:func:`normalising_units`). ``N = diag(1/U) B diag(s)`` is the normalised effectiveness, unit
  free, in the units of the canned tables.
- The normalised mixer is ``pinv(N)`` (n x 6); the physical mixer is
  ``diag(s) pinv(N) diag(1/U)``. When the controlled rows of ``B`` have full rank (every airframe
  flightmix accepts) the physical mixer equals ``diag(s) pinv(B diag(s))``, the pseudo-inverse
  weighted by each actuator's range; with identical rotors it is exactly ``pinv(B)``, the
  convenience script's matrix.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flightmix.firmware import PINV_RELATIVE_THRESHOLD
from flightmix.model import AXIS_NAMES as AXIS_NAMES
from flightmix.model import GRAVITY as GRAVITY
from flightmix.model import WRENCH_AXES, Airframe, Motor, Propeller, RotorModel

#: Labels of the six wrench axes (:data:`flightmix.model.WRENCH_AXES`).
AXES = WRENCH_AXES
#: A diagonal entry of the projection onto the controlled wrench space above this: controlled.
CONTROLLED_AT = 1.0 - 1e-6
#: ... below this: not controlled at all (the airframe has no authority on that axis).
UNCONTROLLED_BELOW = 1e-6
#: Normalised mixer entries smaller than this fraction of the largest are set to 0.
CLEAN_RELATIVE = 1e-7


# -- motor model (section 4 and 10): flightmix.model._motor, the one model --------------------
def motor_coefficients(prop: Propeller, motor: Motor, rho: float) -> tuple[float, float, float]:
    """Coefficients of the steady-state motor equation ``V = a Omega^2 + b Omega + c``.

    ``a = R C_Q rho D^5 / (4 pi^2 K_Q)`` (V s^2/rad^2), ``b = K_V`` (V s/rad), ``c = R i0`` (V),
    with ``K_Q = K_V`` as in the firmware.
    """
    return RotorModel.of(prop, motor, rho).coefficients()


def voltage_for_omega(prop: Propeller, motor: Motor, rho: float, omega: float) -> float:
    """Motor input voltage (V) that holds the rotor at ``omega`` (rad/s)."""
    return RotorModel.of(prop, motor, rho).voltage(omega)


def omega_for_voltage(prop: Propeller, motor: Motor, rho: float, volts: float) -> float:
    """Steady rotor speed (rad/s) at input voltage ``volts``; 0 at or below ``R i0``."""
    return RotorModel.of(prop, motor, rho).omega(volts)


def idle_output(af: Airframe, normalised: bool, idle: float) -> float:
    """The mixer output (Omega^2 or throttle) at which the idle throttle starts to hold."""
    if normalised:
        return idle
    omega = RotorModel.of(af.propeller, af.motor, af.air_density).omega(idle * af.battery_max_v)
    return omega * omega


def full_scale(
    props: Sequence[Propeller], motors: Sequence[Motor], rho: float, volts: float, n_servos: int
) -> NDArray[np.float64]:
    """Full-scale command of each actuator: ``Omega_max^2`` (rad^2/s^2) per rotor, then 1 per
    servo; shape (n_rotors + n_servos,)."""
    rotor = [omega_for_voltage(p, m, rho, volts) ** 2 for p, m in zip(props, motors, strict=True)]
    return np.array(rotor + [1.0] * n_servos, dtype=np.float64)


# -- normalisation ----------------------------------------------------------------------------
def normalising_units(b_full: NDArray[np.float64]) -> NDArray[np.float64]:
    """The unit of each wrench axis (6,) for the normalised (canned-style) form.

    ``b_full`` (6, n) is the wrench per unit of full-range actuator command (``B diag(s)``).

    - Forces (Fx, Fy, Fz): the sum over actuators of ``|b_full[k]|``, the force all actuators
      give together at full command. A quad's Fz row becomes -0.25 on each motor, and a mixer Fz
      of -1 means full thrust on every motor, as in the canned tables.
    - Roll and pitch (Qx, Qy): for each axis, the largest ``|(Qx, Qy)|`` of any one actuator
      that acts on that axis: for a multirotor the arm length times one rotor's full thrust, so
      rotor positions on a unit circle as in the canned tables (quad X: +-0.7071), and for a
      fixed wing the aileron's (elevator's) full torque.
    - Yaw (Qz): the largest ``|Qz|`` of any one actuator (canned tables: +-1 per rotor).

    An axis on which no actuator acts has unit 1 (its row stays zero).
    """
    units = np.ones(6, dtype=np.float64)
    for k in range(3):
        total = float(np.abs(b_full[k]).sum())
        if total > 0.0:
            units[k] = total
    xy = np.hypot(b_full[3], b_full[4])
    for k in (3, 4):
        acting = b_full[k] != 0.0
        if acting.any():
            units[k] = float(xy[acting].max())
    yaw = float(np.abs(b_full[5]).max()) if b_full.shape[1] else 0.0
    if yaw > 0.0:
        units[5] = yaw
    return units


# -- controllability and the inverse ---------------------------------------------------------
@dataclass(frozen=True)
class Controllability:
    """What an airframe can and cannot command, from its normalised effectiveness matrix.

    Attributes
    ----------
    rank
        Rank of the effectiveness matrix (singular values below ``10 * FLT_EPSILON`` of the
        largest count as zero, as in the firmware's inverse).
    singular_values
        Of the normalised effectiveness matrix, largest first.
    condition_number
        Largest over smallest non-zero singular value of the normalised effectiveness matrix
        (unit free; 1 is ideal). ``inf`` when the rank is 0.
    physical_condition_number
        The same for the physical matrix (per Omega^2 and per unit deflection, N and N m); it
        depends on the units and is reported for comparison with other tools.
    controlled
        Wrench axes the airframe commands independently of every other axis.
    uncontrolled
        Axes on which no combination of actuators acts at all (a flat multirotor: Fx, Fy).
    coupled
        Axes the airframe acts on only together with others (e.g. Qz moving with Fz when every
        rotor spins the same way): neither commanded nor free.
    reach
        For each axis, the diagonal of the projection onto the wrench space the actuators span:
        1 controlled, 0 uncontrolled, in between coupled; shape (6,).
    identity_error
        Largest ``|N M - I|`` over the columns of the controlled axes (normalised units): how
        far effectiveness times mixer is from the identity on the controlled axes.
    """

    rank: int
    singular_values: tuple[float, ...]
    condition_number: float
    physical_condition_number: float
    controlled: tuple[str, ...]
    uncontrolled: tuple[str, ...]
    coupled: tuple[str, ...]
    reach: tuple[float, ...]
    identity_error: float


def truncated_pinv(matrix: NDArray[np.float64]) -> tuple[NDArray[np.float64], int]:
    """Pseudo-inverse of ``matrix`` (m x n) with the firmware's relative threshold, and its rank.

    Singular values below ``10 * FLT_EPSILON * sigma_max`` count as zero.
    """
    u, s, vt = np.linalg.svd(matrix, full_matrices=False)
    if s.size == 0 or s[0] == 0.0:
        return np.zeros((matrix.shape[1], matrix.shape[0])), 0
    keep = s > PINV_RELATIVE_THRESHOLD * s[0]
    rank = int(keep.sum())
    inv: NDArray[np.float64] = (vt[:rank].T / s[:rank]) @ u[:, :rank].T
    return inv, rank


def _condition(matrix: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
    s = np.zeros(0)
    if matrix.size:
        s = np.asarray(np.linalg.svd(matrix, compute_uv=False), dtype=np.float64)
    if s.size == 0 or s[0] == 0.0:
        return math.inf, s
    nonzero = s[s > PINV_RELATIVE_THRESHOLD * s[0]]
    return float(nonzero[0] / nonzero[-1]), s


def analyse(
    normalised: NDArray[np.float64], mixer: NDArray[np.float64], physical: NDArray[np.float64]
) -> Controllability:
    """Controllability of a normalised effectiveness matrix (6, n) and its mixer ``pinv`` (n, 6).

    ``physical`` (6, n) is the physical effectiveness, only for its condition number.
    """
    cond, s = _condition(normalised)
    phys_cond, _ = _condition(physical)
    projection = normalised @ mixer
    reach = np.clip(np.diag(projection), 0.0, 1.0)
    controlled = tuple(a for a, r in zip(AXES, reach, strict=True) if r >= CONTROLLED_AT)
    uncontrolled = tuple(a for a, r in zip(AXES, reach, strict=True) if r < UNCONTROLLED_BELOW)
    coupled = tuple(a for a in AXES if a not in controlled and a not in uncontrolled)
    cols = [AXES.index(a) for a in controlled]
    identity = np.eye(6)
    err = float(np.abs(projection[:, cols] - identity[:, cols]).max()) if cols else 0.0
    rank = int((s > PINV_RELATIVE_THRESHOLD * s[0]).sum()) if s.size and s[0] > 0 else 0
    return Controllability(
        rank=rank,
        singular_values=tuple(float(x) for x in s),
        condition_number=cond,
        physical_condition_number=phys_cond,
        controlled=controlled,
        uncontrolled=uncontrolled,
        coupled=coupled,
        reach=tuple(float(x) for x in reach),
        identity_error=err,
    )


def clean(mixer: NDArray[np.float64], uncontrolled: Sequence[str] = ()) -> NDArray[np.float64]:
    """A normalised ``mixer`` (n, 6) with round-off removed.

    Entries below ``CLEAN_RELATIVE`` of the largest entry (the normalised mixer is unit free,
    its entries of order 1) are set to 0, and so are the columns of the ``uncontrolled`` axes:
    a pseudo-inverse leaves 1e-17 and the like where the exact answer is zero, e.g. the Fx and
    Fy columns of a flat multirotor.
    """
    out = mixer.copy()
    top = float(np.abs(out).max()) if out.size else 0.0
    out[np.abs(out) <= CLEAN_RELATIVE * top] = 0.0
    for axis in uncontrolled:
        out[:, AXES.index(axis)] = 0.0
    return out

"""Motor mixing factors (throttle, roll, pitch, yaw per motor), as Betaflight's ``mmix`` and
ArduPilot's ``MotorsMatrix`` hold them, to and from an airframe.

Factors are a **mixer**: motor output = throttle factor x throttle + roll factor x roll + ...
Here they are kept in flightmix's signs: roll positive right side down (+Qx), pitch positive
nose up (+Qy), yaw positive nose right (+Qz, the reaction torque of a CCW rotor), each format
module converting its own signs.

- To factors: the airframe's lift rotors are designed into the normalised mixer
  (:func:`flightmix.design.design_mixer`, ``normalised=True``: the pseudo-inverse of the
  effectiveness), and the rows Fz, Qx, Qy, Qz of its motor columns are scaled: throttle to a
  largest factor of 1, roll and pitch together to a largest of 1, yaw to a largest of 1.
- From factors: the effectiveness is the pseudo-inverse of the factor matrix; rotor i sits at
  ``x = Qy_i / T_i``, ``y = -Qx_i / T_i`` (``r x F`` for an upright rotor), spins CCW when
  ``Qz_i > 0``, and the whole layout is scaled to :data:`~flightmix.formats._base.NOMINAL_ARM_M`
  (factors hold proportions, not sizes). Inverting the designed mixer gives back the layout
  (up to that size) exactly; factors scaled per axis (roll and pitch separately, as ArduPilot's
  ``normalise_rpy_factors`` does at run time) stretch it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import FormatError
from flightmix.formats._base import NOMINAL_ARM_M, lift_rotors
from flightmix.model import Airframe, Rotor

__all__ = ["airframe_from_factors", "mixer_factors"]


def mixer_factors(
    airframe: Airframe, lost: list[str], who: str
) -> tuple[list[Rotor], NDArray[np.float64]]:
    """The lift rotors of ``airframe`` (by output) and their factors, shape (n, 4): throttle,
    roll, pitch, yaw in flightmix's signs (see the module). What ``who`` (the target format)
    cannot carry is added to ``lost``.

    Raises
    ------
    FormatError
        The airframe has no lift rotors.
    AirframeError
        The lift rotors alone cannot control roll, pitch and yaw.
    """
    from flightmix.design import design_mixer

    lift, _ = lift_rotors(airframe, lost, who)
    if not lift:
        raise FormatError(
            f"{airframe.name}: rotors: {who} mixes multirotor motors only, and the airframe has "
            "no lift rotor"
        )
    if airframe.surfaces:
        lost.append(
            f"surfaces ({', '.join(s.name for s in airframe.surfaces)}): {who} mixes motors only"
        )
    lost.append(
        f"sizes: {who} holds mixing proportions, not rotor positions in metres; "
        "motor and propeller constants, battery, mass"
    )
    reduced = replace(
        airframe,
        rotors=tuple(replace(r, axis=(0.0, 0.0, -1.0)) for r in lift),
        surfaces=(),
        allow_uncontrolled=(),
        warnings=(),
    )
    table = design_mixer(reduced, normalised=True).table
    m = np.asarray(table.matrix, dtype=np.float64)
    cols = [r.output for r in lift]
    thr = -m[2, cols]
    rp = m[3:5, cols]
    yaw = m[5, cols]
    out = np.zeros((len(lift), 4))
    out[:, 0] = thr / max(float(np.abs(thr).max()), 1e-300)
    out[:, 1:3] = (rp / max(float(np.abs(rp).max()), 1e-300)).T
    out[:, 3] = yaw / max(float(np.abs(yaw).max()), 1e-300)
    out[np.abs(out) < 1e-9] = 0.0
    return lift, out


def airframe_from_factors(
    name: str,
    outputs: Sequence[int],
    factors: NDArray[np.float64],
    where: Sequence[str],
    *,
    source: str | None = None,
    arm_m: float = NOMINAL_ARM_M,
) -> Airframe:
    """The upright rotors a factor table implies (see the module).

    Parameters
    ----------
    name, source
        For the airframe.
    outputs
        The output channel of each motor.
    factors
        Shape (n, 4): throttle, roll, pitch, yaw in flightmix's signs.
    where
        A location per motor (``"file:line: mmix 2"``) for messages.
    arm_m
        The largest hub distance of the result.

    Raises
    ------
    FormatError
        A motor without throttle or yaw (its spin cannot be told), or factors that do not
        place the motors (all at the centre).
    """
    f = np.asarray(factors, dtype=np.float64)
    e = np.linalg.pinv(f)  # (4, n): T, Qx, Qy, Qz per unit motor output
    positions = []
    spins = []
    for i in range(f.shape[0]):
        t, qx, qy, qz = (float(v) for v in e[:, i])
        if f[i, 0] <= 0.0 or t <= 1e-9:
            raise FormatError(f"{where[i]}: a motor needs a positive throttle factor")
        if abs(qz) <= 1e-9 * max(abs(t), 1.0):
            raise FormatError(
                f"{where[i]}: the factors give this motor no yaw torque, so its spin (CCW or CW) "
                "cannot be told"
            )
        positions.append((qy / t, -qx / t))
        spins.append("CCW" if qz > 0 else "CW")
    reach = max((math.hypot(x, y) for x, y in positions), default=0.0)
    if reach <= 1e-9:
        raise FormatError(f"{where[0]}: the factors place every motor at the centre")
    scale = arm_m / reach
    rotors = tuple(
        Rotor(
            (round(x * scale, 12) + 0.0, round(y * scale, 12) + 0.0, 0.0),
            (0.0, 0.0, -1.0),
            spin,  # type: ignore[arg-type]
            int(out),
        )
        for (x, y), spin, out in zip(positions, spins, outputs, strict=True)
    )
    return Airframe(name=name, rotors=rotors, source=source)

"""The simulator's attitude conversions, in one place: Euler angles <-> quaternion, and the tilt.

Conventions: a quaternion is ``(w, x, y, z)``, scalar first, rotating body axes into NED; the
Euler angles are roll, pitch, yaw (rad) of the aerospace Z-Y-X sequence (yaw applied first),
as rosflight_sim and the firmware's estimator state them. They are the conversions of
``scipy.spatial.transform.Rotation`` (``Rotation.from_euler("ZYX", [yaw, pitch, roll])``,
``as_quat(scalar_first=True)`` and ``as_euler("ZYX")``), written out as closed forms:
``tests/sim/test_attitude.py`` checks them against ``Rotation`` to a few ulps. The simulator
uses the closed forms, not ``Rotation``: its results are pinned to their bits, they run in the
compiled kernels and once per control step, and importing ``scipy.spatial`` takes 1 to 2 s
(it loads ``scipy.linalg``), which every cold first simulation would pay.

:func:`euler_from_quaternion` is plain Python; :func:`euler_into` is its form for the kernels
(compiled with numba when numba is in use; the same float64 operations, so the same bits).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.jit import njit as _njit

__all__ = ["euler_from_quaternion", "euler_into", "quaternion_from_euler", "tilt_rad"]


def quaternion_from_euler(roll: float, pitch: float, yaw: float) -> NDArray[np.float64]:
    """The attitude quaternion ``(w, x, y, z)`` of ``roll``, ``pitch``, ``yaw`` (rad, Z-Y-X).

    >>> quaternion_from_euler(0.0, 0.0, 0.0).tolist()
    [1.0, 0.0, 0.0, 0.0]
    >>> [round(float(c), 6) for c in quaternion_from_euler(0.0, 0.0, math.pi / 2)]
    [0.707107, 0.0, 0.0, 0.707107]
    """
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ]
    )


def _euler(qw: float, qx: float, qy: float, qz: float) -> tuple[float, float, float]:
    """Roll, pitch, yaw (rad) of the unit quaternion ``(qw, qx, qy, qz)``; the pitch's sine is
    clipped to [-1, 1] (a quaternion a rounding off unit length)."""
    roll = math.atan2(2.0 * (qw * qx + qy * qz), 1.0 - 2.0 * (qx * qx + qy * qy))
    s = 2.0 * (qw * qy - qz * qx)
    s = 1.0 if s > 1.0 else (-1.0 if s < -1.0 else s)
    pitch = math.asin(s)
    yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    return roll, pitch, yaw


#: Roll, pitch, yaw (rad) of a quaternion ``(qw, qx, qy, qz)``, as plain Python (the compiled
#: kernels inline :func:`_euler` itself), so that the control loop does not load numba for it.
euler_from_quaternion = _euler


def euler_into(x: NDArray[np.float64], out: NDArray[np.float64], at: int) -> None:
    """Write roll, pitch, yaw (rad) of the simulator state ``x`` (quaternion ``x[6:10]``) to
    ``out[at : at + 3]`` (a kernel)."""
    roll, pitch, yaw = _euler(x[6], x[7], x[8], x[9])
    out[at] = roll
    out[at + 1] = pitch
    out[at + 2] = yaw


def tilt_rad(quaternion: NDArray[np.float64]) -> NDArray[np.float64]:
    """Tilt (rad) of each attitude ``quaternion`` (N, 4) ``w, x, y, z``: the angle between the
    body z axis and the vertical.

    >>> float(tilt_rad(np.array([[1.0, 0, 0, 0]]))[0])
    0.0
    """
    c = 1.0 - 2.0 * (quaternion[:, 1] ** 2 + quaternion[:, 2] ** 2)
    out: NDArray[np.float64] = np.arccos(np.clip(c, -1.0, 1.0))
    return out


if _njit is not None:
    _fast: dict[str, Any] = {"cache": True, "error_model": "numpy"}
    _euler = _njit(inline="always", **_fast)(_euler)
    euler_into = _njit(**_fast)(euler_into)

"""The simulator's attitude conversions (flightmix.sim._attitude) are scipy's Rotation, Z-Y-X."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from flightmix.sim._attitude import (
    euler_from_quaternion,
    euler_into,
    quaternion_from_euler,
    tilt_rad,
)

RNG = np.random.default_rng(23)
#: Roll, pitch, yaw (rad), pitch away from +-90 degrees (where roll and yaw are one angle).
ANGLES = np.column_stack(
    [
        RNG.uniform(-np.pi, np.pi, 200),
        RNG.uniform(-1.5, 1.5, 200),
        RNG.uniform(-np.pi, np.pi, 200),
    ]
)


def test_quaternion_from_euler_is_rotations() -> None:
    ours = np.array([quaternion_from_euler(*a) for a in ANGLES])
    theirs = Rotation.from_euler("ZYX", ANGLES[:, ::-1]).as_quat(scalar_first=True)
    theirs *= np.sign(theirs[:, :1]) * np.sign(ours[:, :1])  # q and -q are one attitude
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-15)


def test_euler_from_quaternion_is_rotations() -> None:
    quats = Rotation.from_euler("ZYX", ANGLES[:, ::-1]).as_quat(scalar_first=True)
    ours = np.array([euler_from_quaternion(*q) for q in quats.tolist()])
    theirs = Rotation.from_quat(quats, scalar_first=True).as_euler("ZYX")[:, ::-1]
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ours, ANGLES, rtol=0, atol=1e-12)


def test_the_kernel_form_has_the_same_bits() -> None:
    state = np.zeros(13)
    out = np.empty(3)
    for a in ANGLES[:20]:
        state[6:10] = quaternion_from_euler(*a)
        euler_into(state, out, 0)
        assert out.tolist() == list(euler_from_quaternion(*state[6:10].tolist()))


def test_tilt_is_the_angle_of_body_z_from_the_vertical() -> None:
    quats = Rotation.from_euler("ZYX", ANGLES[:, ::-1]).as_quat(scalar_first=True)
    body_z = Rotation.from_quat(quats, scalar_first=True).apply([0.0, 0.0, 1.0])
    expected = np.arccos(np.clip(body_z[:, 2], -1.0, 1.0))
    np.testing.assert_allclose(tilt_rad(quats), expected, rtol=0, atol=1e-7)

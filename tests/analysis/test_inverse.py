"""Right inverses the firmware can run: max-authority, failed motors, yaw given up."""

from __future__ import annotations

import numpy as np
import pytest

from flightmix.analysis._inverse import degraded_inverse, max_authority_inverse
from flightmix.errors import AllocationError
from flightmix.firmware._canned import canned_mixer
from flightmix.model._effectiveness import thrust_torque_rows


def canned_w(name: str, n: int) -> np.ndarray:
    e = np.asarray(canned_mixer(name).effectiveness, dtype=np.float64)[:6, :n]
    return thrust_torque_rows(e)


def test_max_authority_is_a_right_inverse_and_never_worse() -> None:
    w = canned_w("hex_x", 6)
    lo, hi = np.full(6, 0.1), np.ones(6)
    res = max_authority_inverse(w, lo, hi, -0.3 * float(np.abs(w[0]).sum()), max_evaluations=60)
    assert np.allclose(w @ res.mixer, np.eye(4), atol=1e-9)
    assert res.fraction >= res.pinv_fraction
    assert res.pinv_fraction == pytest.approx(0.233, abs=0.002)


def test_a_quad_has_one_inverse() -> None:
    w = canned_w("quad_x", 4)
    res = max_authority_inverse(w, np.full(4, 0.1), np.ones(4), -0.5)
    assert np.allclose(res.mixer, np.linalg.inv(w))
    assert res.fraction == pytest.approx(1.0) and res.gain == 1.0


def test_degraded_and_reduced_attitude() -> None:
    w = canned_w("hex_x", 6)
    lo, hi = np.full(6, 0.1), np.ones(6)
    m = degraded_inverse(w, lo, hi, failed=[0])
    assert not m[0].any()
    assert np.allclose(w @ m, np.eye(4), atol=1e-9)  # five rotors still span the four rows
    r = degraded_inverse(w, lo, hi, failed=[0], give_up=["Qz"])
    assert not r[:, 3].any() and not r[0].any()
    assert np.allclose((w @ r)[:3, :3], np.eye(3), atol=1e-9)
    quad = canned_w("quad_x", 4)
    with pytest.raises(AllocationError, match="give-up Qz"):
        degraded_inverse(quad, np.zeros(4), np.ones(4), failed=[1])
    three = degraded_inverse(quad, np.zeros(4), np.ones(4), failed=[1], give_up=["Qz"])
    assert np.allclose((quad @ three)[:3, :3], np.eye(3), atol=1e-9)

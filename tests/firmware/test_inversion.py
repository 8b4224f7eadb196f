"""The firmware's own float32 inversion (``Mixer::invert_mixer``) against the matrices it printed.

The expected matrices are loaded from tests/data/firmware_canned_mixers.json (see conftest.py);
the broken set-ups (a float64 pseudo-inverse, another summation order) must be told apart.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest

from flightmix.firmware import _canned as canned
from flightmix.firmware import _inversion as inversion
from flightmix.firmware._canned import (
    CANNED_NAMES,
    FIXED_WING_IDS,
    canned_mixer,
    firmware_derived_matrix,
    stored_table,
)
from flightmix.firmware._inversion import (
    FIRMWARE_SVD_THRESHOLD,
    FIRMWARE_ZERO_BELOW,
    eigen_jacobi_svd,
    eigen_pinv,
    invert_mixer,
)
from flightmix.firmware._tables import firmware_pinv

IDS = list(range(11))


def _bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


def _n_differing(got: np.ndarray, want: object) -> int:
    return int((_bits(got) != _bits(np.array(want, dtype=np.float32))).sum())


def _total_differing(canned_data, invert) -> int:
    """Entries differing in any bit from the firmware, over every inverted matrix it printed."""
    total = 0
    for i in IDS:
        got = invert(stored_table(i))
        keys = ["secondary"] if i in FIXED_WING_IDS else ["primary", "secondary"]
        total += sum(_n_differing(got, canned_data[i][k]) for k in keys)
    return total


@pytest.mark.parametrize("mixer_id", IDS)
def test_invert_mixer_is_the_firmware_in_every_bit(canned_data, mixer_id):
    got = invert_mixer(stored_table(mixer_id))
    assert got.dtype == np.float32 and got.shape == (10, 10)
    # Ids 0..8: the primary and the secondary are both the inverse; 9 and 10 only as secondary.
    assert _n_differing(got, canned_data[mixer_id]["secondary"]) == 0, CANNED_NAMES[mixer_id]
    if mixer_id not in FIXED_WING_IDS:
        assert _n_differing(got, canned_data[mixer_id]["primary"]) == 0, CANNED_NAMES[mixer_id]
    # The firmware's zeros are +0.0 (it writes 0.0f below 1e-6f).
    assert not np.signbit(got[got == 0]).any()


def test_a_float64_pseudo_inverse_is_not_the_firmware(canned_data):
    # What flightmix did before issue 21: close (2e-6) but not the same bits.
    assert _total_differing(canned_data, invert_mixer) == 0
    assert _total_differing(canned_data, firmware_pinv) > 100


def test_the_order_of_the_final_sum_matters(canned_data, monkeypatch):
    # Summing the product V diag(1/s) U^T from the last singular value (not Eigen's order) or
    # dividing by sigma (not Eigen's reciprocal-then-product) changes bits the firmware printed.
    def reversed_sum(lhs: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        out = np.zeros((lhs.shape[0], rhs.shape[1]), dtype=np.float32)
        for k in reversed(range(lhs.shape[1])):
            out = out + lhs[:, k : k + 1] * rhs[k : k + 1, :]
        return out

    with monkeypatch.context() as m:
        m.setattr(inversion, "_gemm", reversed_sum)
        assert _total_differing(canned_data, invert_mixer) > 0
    assert _total_differing(canned_data, invert_mixer) == 0


def test_the_single_rows_of_the_product_keep_four_partial_sums():
    # Read from Eigen's GEBP kernel (SSE, no FMA), not covered by the firmware's data (rows 8 and
    # 9 only carry the rank-1 ESC table there): rows 0..7 sum k = 0..r-1 in order; rows 8 and 9
    # in columns 0..7 add (c0 + c1) + (c2 + c3), c_m the terms with k = m (mod 4).
    tiny = np.float32(2.0**-24)  # half an ulp of 1: lost when added to 1 alone
    lhs = np.ones((10, 4), dtype=np.float32)
    rhs = np.ones((4, 10), dtype=np.float32)
    rhs[1:, :] = tiny
    out = inversion._gemm(lhs, rhs)
    in_order = (np.float32(1) + tiny) + tiny + tiny  # 1.0: every half ulp is rounded away
    paired = (np.float32(1) + tiny) + (tiny + tiny)  # 1 + 2^-23
    assert in_order != paired
    assert (out[:8, :] == in_order).all()
    assert (out[8:, :8] == paired).all()
    assert (out[8:, 8:] == in_order).all()


def test_rank_threshold_is_ten_float_epsilons():
    assert np.float32(10) * np.finfo(np.float32).eps == FIRMWARE_SVD_THRESHOLD
    small = float(FIRMWARE_SVD_THRESHOLD)
    kept = np.diag(np.float32([1.0, 2 * small] + [0.0] * 8))
    dropped = np.diag(np.float32([1.0, small / 2] + [0.0] * 8))
    assert eigen_pinv(kept)[1, 1] == np.float32(1) / np.float32(2 * small)
    assert eigen_pinv(dropped)[1, 1] == 0.0
    assert eigen_pinv(dropped)[0, 0] == 1.0
    assert not eigen_pinv(np.zeros((10, 10), dtype=np.float32)).any()


def test_entries_under_one_micro_are_zeroed_as_float32():
    assert np.float32(1e-6) == FIRMWARE_ZERO_BELOW
    at = np.eye(10, dtype=np.float32) * np.float32(1e6)  # inverse exactly 1e-6f: kept
    above = at * np.nextafter(np.float32(1), np.float32(2))  # inverse just under 1e-6f: zeroed
    assert (np.diagonal(invert_mixer(at)) == np.float32(1e-6)).all()
    assert not invert_mixer(above).any()
    assert np.diagonal(eigen_pinv(above)).min() > 0  # the SVD kept it; the firmware zeroes it


def test_jacobi_svd_is_an_svd():
    rng = np.random.default_rng(21)
    for _ in range(5):
        a = rng.normal(size=(10, 10)).astype(np.float32)
        a[rng.integers(0, 10), :] = 0  # rank-deficient, like the canned tables
        u, s, v = eigen_jacobi_svd(a)
        assert u.dtype == s.dtype == v.dtype == np.float32
        assert (np.diff(s) <= 0).all() and (s >= 0).all()
        np.testing.assert_allclose(u.T @ u, np.eye(10), atol=1e-5)
        np.testing.assert_allclose(v.T @ v, np.eye(10), atol=1e-5)
        np.testing.assert_allclose((u * s) @ v.T, a, atol=1e-5)
        want = np.linalg.svd(a.astype(np.float64), compute_uv=False)
        np.testing.assert_allclose(s, want, atol=1e-5)
        np.testing.assert_allclose(eigen_pinv(a), np.linalg.pinv(a.astype(np.float64)), atol=1e-3)


def test_bad_shapes_and_values_are_refused():
    with pytest.raises(ValueError, match="square"):
        eigen_jacobi_svd(np.zeros((3, 4), dtype=np.float32))
    with pytest.raises(ValueError, match="10 x 10"):
        eigen_pinv(np.eye(4, dtype=np.float32))
    bad = np.eye(10, dtype=np.float32)
    bad[0, 0] = np.inf
    with pytest.raises(ValueError, match="non-finite"):
        invert_mixer(bad)


@pytest.mark.parametrize("mixer_id", IDS)
def test_firmware_derived_matrix_is_what_the_boot_writes(canned_data, mixer_id):
    pri = firmware_derived_matrix(mixer_id)
    sec = firmware_derived_matrix(CANNED_NAMES[mixer_id], as_secondary=True)
    assert _n_differing(pri, canned_data[mixer_id]["primary"]) == 0
    assert _n_differing(sec, canned_data[mixer_id]["secondary"]) == 0
    assert pri is canned_mixer(mixer_id).matrix and not pri.flags.writeable
    if mixer_id in FIXED_WING_IDS:  # a canned fixed-wing primary is the table itself
        assert np.array_equal(pri, stored_table(mixer_id))
    if mixer_id == 10:  # the V-tail's inverse is not its table (its gains double)
        assert not np.array_equal(pri, sec)


def test_inversion_is_lazy_cached_and_fast():
    # CPU time of the child, not wall time: the suite's other worker (and anything else on the
    # machine) may hold the cores while it runs; the inversions are single-threaded numpy code.
    code = textwrap.dedent(
        """
        import time
        from flightmix.firmware import _canned as canned
        assert canned._inverted.cache_info().currsize == 0, "computed at import"
        t0 = time.process_time()
        for i in range(11):
            canned.canned_mixer(i)
            canned.canned_mixer(i, as_secondary=True)
        first = time.process_time() - t0
        assert canned._inverted.cache_info().currsize == 11
        t0 = time.process_time()
        for i in range(11):
            canned.canned_mixer(i, as_secondary=True)
        again = time.process_time() - t0
        print(first, again)
        """
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    first, again = (float(x) for x in done.stdout.split())
    assert first < 0.2, f"all 11 canned inversions took {first:.3f} s of CPU"
    assert again < first


def test_cache_is_shared_by_primary_and_secondary():
    canned._inverted.cache_clear()
    canned._canned.cache_clear()
    a = canned_mixer("hex_x").matrix
    b = canned_mixer("hex_x", as_secondary=True).matrix
    assert canned._inverted.cache_info().misses == 1
    assert np.array_equal(_bits(a), _bits(b))

"""The attainable-set geometry against brute-force linear programs and hand-computed cases."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from flightmix.analysis._attainable import (
    acai,
    polytope_vertices,
    polytope_volume,
    ray_limit,
    torque_slice,
    zonotope_halfspaces,
    zonotope_volume,
)
from flightmix.firmware._canned import canned_mixer
from flightmix.model._effectiveness import rank, thrust_torque_rows

GRAVITY_PAPER = 9.8  # Du, Quan, Cai use g = 9.8 m/s^2


def canned_w(name: str) -> np.ndarray:
    e = np.asarray(canned_mixer(name).effectiveness, dtype=np.float64)[:6]
    cols = [i for i in range(e.shape[1]) if np.any(e[:, i] != 0)]
    return thrust_torque_rows(e[:, cols])


def random_airframe(rng: np.random.Generator, n: int) -> np.ndarray:
    """Fz, Qx, Qy, Qz rows of a random flat multirotor (arbitrary positions and spins)."""
    ang = rng.uniform(0, 2 * np.pi, n)
    arm = rng.uniform(0.1, 0.4, n)
    thrust = rng.uniform(0.5, 1.5, n)
    spin = rng.choice([-1.0, 1.0], n)
    return np.vstack(
        [-thrust, -arm * np.sin(ang) * -thrust, arm * np.cos(ang) * -thrust, 0.05 * spin * thrust]
    )


def lp_member(w: np.ndarray, lo: np.ndarray, hi: np.ndarray, x: np.ndarray) -> bool:
    res = linprog(np.zeros(w.shape[1]), A_eq=w, b_eq=x, bounds=list(zip(lo, hi, strict=True)),
                  method="highs")  # fmt: skip
    return bool(res.status == 0)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_halfspaces_agree_with_linear_programs(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(5, 9))
    w = random_airframe(rng, n)
    lo, hi = np.full(n, 0.1), np.ones(n)
    h = zonotope_halfspaces(w, lo, hi)
    centre = w @ (0.5 * (lo + hi))
    spread = np.abs(w).sum(axis=1) * 0.6
    pts = centre + spread * rng.uniform(-1, 1, (120, 4))
    inside = h.contains(pts, tol=1e-12)
    assert 0 < inside.sum() < len(pts)  # the test exercises both answers
    for p, ins in zip(pts, inside, strict=True):
        assert lp_member(w, lo, hi, p) == bool(ins)


@pytest.mark.parametrize("seed", [4, 5, 6, 7])
def test_volume_and_axis_limits_against_lp(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = 6
    w = random_airframe(rng, n)
    lo, hi = np.zeros(n), np.ones(n)
    h = zonotope_halfspaces(w, lo, hi)
    # 4-D volume: closed form against the convex hull of the exact vertices
    assert polytope_volume(polytope_vertices(h)) == pytest.approx(zonotope_volume(w, lo, hi),
                                                                  rel=1e-9)  # fmt: skip
    fz = 0.5 * float(w[0].sum())
    sl = torque_slice(h, fz)
    if not lp_member(w, lo, hi, np.array([fz, 0.0, 0.0, 0.0])):
        assert not sl.axis_limits.any()  # limits are counted from zero torque
        return
    for k in range(3):
        for j, sign in enumerate((-1.0, 1.0)):
            # maximise sign * Q_k with Fz = fz and the other torques 0: an LP over u
            a_eq = np.vstack([w[0], *(w[1 + m] for m in range(3) if m != k)])
            b_eq = np.zeros(a_eq.shape[0])
            b_eq[0] = fz
            res = linprog(-sign * w[1 + k], A_eq=a_eq, b_eq=b_eq, bounds=[(0, 1)] * n,
                          method="highs")  # fmt: skip
            if res.status == 2:  # zero torque not attainable at this thrust
                assert sl.axis_limits[k, j] == 0.0
                continue
            assert res.status == 0
            best = float(sign * w[1 + k] @ res.x)
            assert sl.axis_limits[k, j] == pytest.approx(max(best, 0.0), rel=1e-7, abs=1e-12)


def test_quad_x_by_hand() -> None:
    """Quad X at Fz = -0.5, bounds [0.1, 1]: the stored table has +-0.7071, so each unit of
    roll moves a motor by 1 / (4 x 0.7071) from 0.5 and the idle floor binds at
    0.4 x 4 x 0.7071 = 1.13136;
    each unit of yaw by 0.25, so 0.4 / 0.25 = 1.6. The 4-D set is a parallelotope of volume
    |det W| 0.9^4."""
    w = canned_w("quad_x")
    h = zonotope_halfspaces(w, 0.1, 1.0)
    sl = torque_slice(h, -0.5)
    assert sl.axis_limits[0] == pytest.approx([0.4 * 4 * 0.7071] * 2, rel=1e-6)
    assert sl.axis_limits[2] == pytest.approx([1.6, 1.6], rel=1e-9)
    assert zonotope_volume(w, 0.1, 1.0) == pytest.approx(abs(np.linalg.det(w)) * 0.9**4)
    # |det| of the canned quad X rows (float32 table): 0.25 x 1 x 16 x 0.7071^2
    assert abs(np.linalg.det(w)) == pytest.approx(4 * 0.7071**2, rel=1e-6)


@pytest.mark.parametrize("name", ["hex_x", "octo_x", "x8", "y6"])
def test_canned_volume_closed_form(name: str) -> None:
    w = canned_w(name)
    h = zonotope_halfspaces(w, 0.1, 1.0)
    assert polytope_volume(polytope_vertices(h)) == pytest.approx(zonotope_volume(w, 0.1, 1.0),
                                                                  rel=1e-9)  # fmt: skip


def test_hexagon_ray_limit_by_hand() -> None:
    # generators (1, 0), (0, 1), (1, 1) on [0, 1]: a hexagon; from (1, 1) towards +x the
    # edge x - y <= 1 binds at x = 2
    h = zonotope_halfspaces([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0]], 0.0, 1.0)
    assert ray_limit(h, [1.0, 1.0], [1.0, 0.0]) == pytest.approx(1.0)
    assert ray_limit(h, [1.0, 1.0], [1.0, 1.0]) == pytest.approx(1.0)


# -- Du, Quan, Cai (2015): hexacopter rotor failures ------------------------------------------
def du_hexacopter(spins: str) -> np.ndarray:
    """(T, L, M, N) per rotor lift for the paper's hexacopter: arm 0.275 m, rotor i at
    (i - 1) 60 degrees, torque-to-lift ratio 0.1 m, P = +1, N = -1."""
    phi = np.arange(6) * np.pi / 3
    d, k_mu = 0.275, 0.1
    s = np.array([1.0 if c == "P" else -1.0 for c in spins])
    return np.vstack([np.ones(6), -d * np.sin(phi), d * np.cos(phi), k_mu * s])


HOVER = np.array([1.535 * GRAVITY_PAPER, 0.0, 0.0, 0.0])
K = 6.0  # maximum lift per rotor (N)


def test_du_alternating_hexacopter_not_controllable_after_any_single_failure() -> None:
    b = du_hexacopter("PNPNPN")
    assert acai(b, 0.0, K, HOVER) > 0
    for failed in range(6):
        hi = np.full(6, K)
        hi[failed] = 0.0
        live = [i for i in range(6) if i != failed]
        assert rank(b[:, live]) == 4  # a rank check says "fine"
        assert acai(b, 0.0, hi, HOVER) == 0.0  # but hover is on the boundary


def test_du_ppnnpn_controllable_after_some_failures_only() -> None:
    b = du_hexacopter("PPNNPN")
    values = []
    for failed in range(6):
        hi = np.full(6, K)
        hi[failed] = 0.0
        values.append(acai(b, 0.0, hi, HOVER))
    assert [v > 0 for v in values] == [True, True, True, True, False, False]
    assert values[0] == pytest.approx(values[3]) and values[1] == pytest.approx(values[2])


def test_acai_of_a_flat_set_is_zero_inside() -> None:
    # two generators in 3-D: a flat parallelogram; its centre is on its (3-D) boundary
    g = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    assert acai(g, -1.0, 1.0, [0.0, 0.0, 0.0]) == 0.0
    assert acai(g, -1.0, 1.0, [0.0, 0.0, 2.0]) == pytest.approx(-2.0)

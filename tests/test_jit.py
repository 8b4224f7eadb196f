"""flightmix.jit: numba loaded once, without importing scipy.linalg at every start."""

from __future__ import annotations

import subprocess
import sys

import pytest

from flightmix import jit


def _run(code: str) -> str:
    env = {"PATH": "/usr/bin:/bin", "HOME": "/tmp"}
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.strip()


@pytest.mark.skipif(not jit.HAVE_JIT, reason="numba is not in use")
def test_a_mix_does_not_import_scipy_linalg_and_scipy_still_works_after() -> None:
    out = _run(
        "import sys, numpy as np, flightmix\n"
        "m = flightmix.Mixer({'PRIMARY_MIXER': 2})\n"
        "m.mix_batch(np.zeros((4096, 6), np.float32))\n"
        "print('scipy.linalg' in sys.modules)\n"
        "import scipy.linalg.cython_blas, scipy.linalg\n"
        "import numba\n"
        "@numba.njit\n"
        "def dot(a, b):\n"
        "    return np.dot(a, b)\n"
        "print(dot(np.ones(3), np.ones(3)))\n"
    )
    assert out.splitlines() == ["False", "3.0"]


@pytest.mark.skipif(not jit.HAVE_JIT, reason="numba is not in use")
def test_numba_is_left_as_it_is_when_scipy_linalg_came_first() -> None:
    out = _run(
        "import scipy.linalg, flightmix.jit, numba.np.arraymath as am\nprint(am._HAVE_BLAS)\n"
    )
    assert out == "True"

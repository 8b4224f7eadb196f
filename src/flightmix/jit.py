"""numba, loaded in one place for every compiled kernel of flightmix.

``njit`` is :func:`numba.njit`, or None when numba is missing or ``FLIGHTMIX_NO_JIT`` is set
(the kernels then run as plain Python); ``prange`` is :func:`numba.prange` or :func:`range`.

Start-up cost. numba's array functions check once, as they load, whether SciPy's BLAS is
there; the check imports :mod:`scipy.linalg`, 0.1 to 0.25 s of every command's start on a
2-core machine. flightmix's kernels call no BLAS. So, unless something has already imported
:mod:`scipy.linalg`, the check is made to fail while those functions load (the module is
hidden from the import system for that moment, then put back). The one effect on other numba
code in the same program: compiled ``np.convolve`` and ``np.correlate`` use numba's own loop
instead of BLAS. Compiled ``np.dot`` and ``np.linalg`` still import and use SciPy when they
are compiled, as they always have. Should a numba version load differently, numba is loaded
again without the trick.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from typing import Any

_BLAS_PROBE = "scipy.linalg.cython_blas"


def _load_numba() -> Any:
    if os.environ.get("FLIGHTMIX_NO_JIT"):
        raise ImportError("FLIGHTMIX_NO_JIT is set")
    import numba

    if "scipy.linalg" in sys.modules or "numba.np.arraymath" in sys.modules:
        return numba
    sys.modules[_BLAS_PROBE] = None  # type: ignore[assignment]  # makes the import fail
    try:
        import numba.np.arraymath
    except ImportError:  # pragma: no cover - a numba that needs the module here after all
        sys.modules.pop(_BLAS_PROBE, None)
        for name in [m for m in sys.modules if m.startswith("numba.np.arraymath")]:
            del sys.modules[name]
        import numba.np.arraymath
    finally:
        if sys.modules.get(_BLAS_PROBE, 0) is None:
            del sys.modules[_BLAS_PROBE]
    return numba


try:  # pragma: no cover - exercised by whichever environment runs the tests
    _numba = _load_numba()
    njit: Callable[..., Any] | None = _numba.njit
    prange: Any = _numba.prange
    HAVE_JIT = True
except ImportError:  # pragma: no cover
    njit = None
    prange = range
    HAVE_JIT = False

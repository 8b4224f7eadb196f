"""numba, for every compiled kernel of flightmix, loaded when a kernel is first needed.

``njit(**options)(func)`` marks ``func`` as a kernel: it returns a :class:`Kernel` that numba
compiles (or loads from its on-disk cache) on the first call, or None when numba is missing or
``FLIGHTMIX_NO_JIT`` is set (the kernels then run as plain Python). ``prange`` is :func:`range`
until numba is loaded; the kernels' modules then see :func:`numba.prange` in its place.

Why numba waits. Loading it and the kernels' machinery is most of the start of a command:
0.5 to 0.9 s, against 0.07 s for the rest. A command that mixes one command, or checks a
parameter file (one hover mix), does not need it: a kernel marked ``interpret_first`` (the
single mix) runs as Python for the first :data:`INTERPRETED_CALLS` calls of a process, which
gives the same bits (the test suite compares them on the firmware's cases), at about 0.1 ms a
call. Any other kernel's call, or the call after those, loads numba; every kernel module's
names are then bound to the compiled kernels, so numba's own calls between kernels are
compiled calls.

Start-up cost of numba itself. numba's array functions check once, as they load, whether
SciPy's BLAS is there; the check imports :mod:`scipy.linalg`, 0.1 to 0.25 s on a 2-core
machine. flightmix's kernels call no BLAS. So, unless something has already imported
:mod:`scipy.linalg`, the check is made to fail while those functions load (the module is
hidden from the import system for that moment, then put back). The one effect on other numba
code in the same program: compiled ``np.convolve`` and ``np.correlate`` use numba's own loop
instead of BLAS. Compiled ``np.dot`` and ``np.linalg`` still import and use SciPy when they
are compiled, as they always have. Should a numba version load differently, numba is loaded
again without the trick.
"""

from __future__ import annotations

import importlib.util
import os
import sys
import threading
from collections.abc import Callable
from typing import Any

import numpy as np

#: Calls of ``interpret_first`` kernels that run as Python before numba is loaded, in a
#: process (about 0.1 s of Python mixing, against 0.5-0.9 s to load numba).
INTERPRETED_CALLS = 1000

#: Whether numba compiles the kernels (it is loaded on the first call that needs it).
HAVE_JIT = not os.environ.get("FLIGHTMIX_NO_JIT") and importlib.util.find_spec("numba") is not None

prange: Any = range

_BLAS_PROBE = "scipy.linalg.cython_blas"
_lock = threading.RLock()
_local = threading.local()
_kernels: list[Kernel] = []
_numba: Any = None
_failed = False
_interpreted_calls = 0


class Kernel:
    """A function that numba compiles on its first compiled call (see the module docstring).

    Before numba is loaded, a kernel marked ``interpret_first`` runs as Python for the first
    :data:`INTERPRETED_CALLS` calls of the process, and so does every kernel it calls.
    """

    __slots__ = ("compiled", "interpret_first", "options", "py_func")

    def __init__(
        self, py_func: Callable[..., Any], options: dict[str, Any], interpret_first: bool
    ) -> None:
        self.py_func = py_func
        self.options = options
        self.interpret_first = interpret_first
        self.compiled: Any = None

    def __call__(self, *args: Any) -> Any:
        if self.compiled is not None:
            return self.compiled(*args)
        if _numba is None and getattr(_local, "interpreted", False):
            return self.py_func(*args)
        if _failed or (self.interpret_first and _numba is None and _take_interpreted_call()):
            # As compiled code does, overflow to inf and NaNs pass without a numpy warning.
            _local.interpreted = True
            try:
                with np.errstate(all="ignore"):
                    return self.py_func(*args)
            finally:
                _local.interpreted = False
        load()
        return (self.compiled or self.py_func)(*args)

    def __repr__(self) -> str:
        state = "compiled" if self.compiled is not None else "not compiled yet"
        return f"<flightmix kernel {self.py_func.__qualname__} ({state})>"


def _take_interpreted_call() -> bool:
    global _interpreted_calls
    with _lock:
        _interpreted_calls += 1
        return _interpreted_calls <= INTERPRETED_CALLS


def _njit_factory(
    *, interpret_first: bool = False, **options: Any
) -> Callable[[Callable[..., Any]], Any]:
    def mark(func: Callable[..., Any]) -> Any:
        kernel = Kernel(func, options, interpret_first)
        with _lock:
            _kernels.append(kernel)
            if _numba is not None:  # a module imported after numba was loaded
                _compile(kernel, _numba)
                return kernel.compiled
        return kernel

    return mark


#: ``njit(**numba_options)(func)``, plus ``interpret_first=True`` for a kernel whose first
#: calls may run as Python (see the module docstring); None without numba.
njit: Callable[..., Any] | None = _njit_factory if HAVE_JIT else None


def loaded() -> bool:
    """Whether numba is loaded (every kernel is then compiled on its first call)."""
    return _numba is not None


def load() -> None:
    """Load numba and bind every kernel module's names to compiled kernels (idempotent).

    If numba cannot be loaded after all, the kernels stay Python functions.
    """
    global _numba, _failed
    if _numba is not None or _failed:
        return
    with _lock:
        if _numba is not None or _failed:
            return
        try:
            numba = _load_numba()
        except ImportError:  # pragma: no cover - a numba that is present but broken
            _failed = True
            return
        for kernel in _kernels:
            _compile(kernel, numba)
        _numba = numba
        _rebind()


def _compile(kernel: Kernel, numba: Any) -> None:
    names = kernel.py_func.__globals__
    for name in ("prange", "_prange"):
        if names.get(name) is range:
            names[name] = numba.prange
    kernel.compiled = numba.njit(**kernel.options)(kernel.py_func)


def _rebind() -> None:
    """Every name of a flightmix module that holds a kernel now holds the compiled one:
    numba, compiling a kernel that calls another, finds a dispatcher there, not a Kernel."""
    for name, module in list(sys.modules.items()):
        if name != "flightmix" and not name.startswith("flightmix."):
            continue
        space = getattr(module, "__dict__", {})
        for attr, value in list(space.items()):
            if isinstance(value, Kernel) and value.compiled is not None:
                space[attr] = value.compiled


def _load_numba() -> Any:
    import numba

    if "scipy.linalg" in sys.modules or "numba.np.arraymath" in sys.modules:
        return numba
    sys.modules[_BLAS_PROBE] = None  # type: ignore[assignment]  # makes the import fail
    try:
        import numba.np.arraymath  # its BLAS check runs now
    except ImportError:  # pragma: no cover - a numba that needs the module here after all
        sys.modules.pop(_BLAS_PROBE, None)
        for name in [m for m in sys.modules if m.startswith("numba.np.arraymath")]:
            del sys.modules[name]
        import numba.np.arraymath  # its BLAS check runs now
    finally:
        if sys.modules.get(_BLAS_PROBE, 0) is None:
            del sys.modules[_BLAS_PROBE]
    return numba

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

Compiling, once after an install. numba compiles a kernel for each set of argument types on
its first call, and keeps it in its on-disk cache (``cache=True``), so that later processes
load it in milliseconds. A kernel marked ``parallel=True`` (the batch mixer on both cores, the
CSV formatter) is the slow one to compile (the batch mixer: 10 s on two quiet cores against 5 s
serially). Unless its parallel code is in numba's cache already, its calls run the same
function compiled serially (its "serial twin": the same bits, as every row is computed on its
own), and the parallel code is compiled only by :func:`compile_parallel` (``flightmix warmup``)
or after :data:`PARALLEL_COMPILE_AFTER_ROWS` rows of one process went through the twin.

The library prints nothing. An observer (:func:`set_compile_observer`; the command line
installs one) is told when a compile starts and ends: the first call of a kernel for new
argument types, which takes milliseconds when numba's cache has it and seconds when it does
not.

Interrupts. An exception raised into a compile (Ctrl-C, or one raised from another thread)
can leave numba's half-built objects behind, so that the next call fails ("no compiled object
yet for <Library ...>"); numba's callbacks swallow some (printing "Exception ignored"). So
when anything escapes a compile (or was swallowed by one), every kernel gets a new numba
dispatcher built from its Python function (loading from the on-disk cache what was saved), the
kernel modules' names are bound to them, and the exception is raised to the caller.
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
import sys
import threading
import time
import types
from collections.abc import Callable, Iterator
from typing import Any, Protocol

import numpy as np

#: Calls of ``interpret_first`` kernels that run as Python before numba is loaded, in a
#: process (about 0.1 s of Python mixing, against 0.5-0.9 s to load numba).
INTERPRETED_CALLS = 1000

#: Whether numba compiles the kernels (it is loaded on the first call that needs it).
HAVE_JIT = not os.environ.get("FLIGHTMIX_NO_JIT") and importlib.util.find_spec("numba") is not None

#: Rows a process sends through the serial twin of a ``parallel=True`` kernel before the
#: parallel code is compiled (4 to 10 s, once after an install: numba caches it for the runs
#: that follow, which then run on every core).
PARALLEL_COMPILE_AFTER_ROWS = 50_000_000

prange: Any = range


class CompileObserver(Protocol):
    """Told when numba starts and ends compiling (or loading from its cache) a kernel."""

    def compile_started(self, what: str, typical_seconds: float | None) -> None:
        """A compile of ``what`` (a description) started; ``typical_seconds``: how long it
        took from a cold cache on a quiet 2-core machine, when known."""

    def compile_finished(self, what: str, seconds: float) -> None:
        """The compile of ``what`` ended (also when it failed) after ``seconds``."""


#: What each kernel is, for the compile notes: (module, function) -> (description, seconds
#: it took from a cold cache on the 2-core machine, load average 1.3, 2026-12-23:
#: benchmarks/bench_coldstart.py prints them; the single mix and the physics measured again
#: after mix_row was inlined, scaled by the CPU time saved: the physics now compiles the
#: mixing loop itself, as a cold first sim no longer compiles the single mix before it).
KERNEL_NOTES: dict[tuple[str, str], tuple[str, float | None]] = {
    ("flightmix.firmware._kernel", "mix_one"): ("the single mix", 4.0),
    ("flightmix.firmware._kernel", "mix_many"): ("the batch mixer", 5.0),
    ("flightmix.firmware._kernel", "mix_many_threads"): ("the batch mixer on all cores", 10.0),
    ("flightmix.firmware._kernel", "saturate_rows"): ("the output stage", None),
    ("flightmix.logs._csvformat", "_format_all_threads"): ("the CSV formatter on all cores", 4.3),
    ("flightmix.logs._csvformat", "_format_all_threads__serial"): ("the CSV formatter", 3.0),
    ("flightmix.sim._cycle", "control_cycle"): ("the simulator's physics", 11.0),
    ("flightmix.sim._cycle", "control_cycle_outputs"): ("the simulator's physics", None),
    ("flightmix.sim._physics", "_integrate"): ("the simulator's physics", None),
    ("flightmix.firmware._controller_kernel", "control_cycle"): ("the firmware controller", 1.5),
    ("flightmix.alloc._kernels", "px4_one"): ("the PX4 allocator", 3.0),
    ("flightmix.alloc._kernels", "px4_batch"): ("the PX4 allocator", None),
    ("flightmix.alloc._kernels", "ardupilot_one"): ("the ArduPilot allocator", None),
    ("flightmix.alloc._kernels", "betaflight_one"): ("the Betaflight allocator", None),
    ("flightmix.alloc._kernels", "ardupilot_batch"): ("the ArduPilot allocator", None),
    ("flightmix.alloc._kernels", "betaflight_batch"): ("the Betaflight allocator", None),
}

#: A ``parallel=True`` kernel whose serial twin is another kernel of its module (the same
#: arguments and bits), so that small and large batches share one compiled serial variant.
SERIAL_TWINS: dict[tuple[str, str], str] = {
    ("flightmix.firmware._kernel", "mix_many_threads"): "mix_many",
}

_observer: CompileObserver | None = None
_parallel_wanted = False
_renewing = False  # set while _renew runs
_hook_users = 0  # compiles watching sys.unraisablehook (see _watch_unraisable)
_hook_previous: Any = None
_swallowed: dict[int, list[BaseException]] = {}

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
    ``compiled`` is what the kernel modules' names are bound to once numba is loaded: numba's
    dispatcher, or for a ``parallel=True`` kernel a :class:`ParallelKernel`.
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
        cold = getattr(_local, "cold", False)
        if _failed or (
            _numba is None and (cold or (self.interpret_first and _take_interpreted_call()))
        ):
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


class _NotCached(Exception):
    """The parallel code of a kernel is neither compiled nor in numba's cache."""


class ParallelKernel:
    """A ``parallel=True`` kernel once numba is loaded (called from Python only): its parallel
    code when that is compiled or in numba's cache, else its serial twin (the same bits); see
    the module docstring."""

    __slots__ = ("allowed", "parallel", "serial", "serial_only", "serial_rows")

    def __init__(self, parallel: Any, serial: Any) -> None:
        self.parallel = parallel
        self.serial = serial
        self.serial_only = False
        self.serial_rows = 0
        self.allowed = False  # compile the parallel code (rows, or compile_parallel())

    def __call__(self, *args: Any) -> Any:
        if not self.serial_only or _parallel_wanted or self.allowed:
            try:
                return self.parallel(*args)
            except _NotCached:
                self.serial_only = True
        self.serial_rows += int(getattr(args[0], "shape", (0,))[0]) if args else 0
        if self.serial_rows >= PARALLEL_COMPILE_AFTER_ROWS:
            self.allowed = True
        return self.serial(*args)

    def __repr__(self) -> str:
        return f"<flightmix parallel kernel {self.parallel.py_func.__qualname__}>"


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


@contextlib.contextmanager
def interpreted_while_cold() -> Iterator[None]:
    """Within the block, on this thread: while numba is not loaded, every kernel called runs
    as Python (the same bits, as an ``interpret_first`` kernel's first calls) and numba is not
    loaded for it; once numba is loaded (a command that needed it already), the kernels run
    compiled as always.

    For a few thousand rows of mixing, where loading numba (0.5 to 0.9 s) or compiling a kernel
    it has not cached (seconds) would cost more than the Python (``flightmix design``'s torque
    authority). Calls in the block do not count against :data:`INTERPRETED_CALLS`.
    """
    previous = getattr(_local, "cold", False)
    _local.cold = True
    try:
        yield
    finally:
        _local.cold = previous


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
    """Give ``kernel`` new numba dispatchers (nothing is compiled until they are called)."""
    names = kernel.py_func.__globals__
    for name in ("prange", "_prange"):
        if names.get(name) is range:
            names[name] = numba.prange
    options = dict(kernel.options)
    if not options.get("parallel"):
        kernel.compiled = _dispatcher(numba, kernel.py_func, options, parallel_of=None)
        return
    twin = SERIAL_TWINS.get((kernel.py_func.__module__, kernel.py_func.__qualname__))
    found = [k for k in _kernels if k.py_func.__module__ == kernel.py_func.__module__
             and k.py_func.__qualname__ == twin and k.compiled is not None]  # fmt: skip
    if found:
        serial = found[0].compiled
    else:
        serial = _dispatcher(
            numba, _serial_twin(kernel.py_func), {**options, "parallel": False}, parallel_of=None
        )
    wrapper = ParallelKernel(None, serial)
    wrapper.parallel = _dispatcher(numba, kernel.py_func, options, parallel_of=wrapper)
    kernel.compiled = wrapper


def _serial_twin(func: Callable[..., Any]) -> Callable[..., Any]:
    """A copy of ``func`` under another name (numba's on-disk cache is keyed by function name,
    not by compile options), to be compiled without ``parallel``: ``prange`` is then ``range``."""
    name = f"{func.__name__}__serial"
    code = func.__code__.replace(co_name=name, co_qualname=f"{func.__qualname__}__serial")
    twin = types.FunctionType(code, func.__globals__, name, func.__defaults__, func.__closure__)
    twin.__qualname__ = code.co_qualname
    twin.__module__ = func.__module__
    twin.__doc__ = func.__doc__
    twin.__kwdefaults__ = func.__kwdefaults__
    return twin


def _dispatcher(
    numba: Any, func: Callable[..., Any], options: dict[str, Any], parallel_of: Any
) -> Any:
    """numba's dispatcher of ``func``, with its compile step (``_compile_for_args``, run only
    when no compiled code fits the arguments) wrapped by :func:`_guarded_compile`."""
    disp = numba.njit(**options)(func)
    disp._compile_for_args = _guarded_compile(disp, disp._compile_for_args, parallel_of)
    return disp


def _guarded_compile(disp: Any, compile_for_args: Any, parallel_of: Any) -> Any:
    what, typical = KERNEL_NOTES.get(
        (disp.py_func.__module__, disp.py_func.__qualname__), (disp.py_func.__qualname__, None)
    )

    def guarded(*args: Any, **kws: Any) -> Any:
        if getattr(_local, "compiling", False):  # not the outermost compile of this thread
            return compile_for_args(*args, **kws)
        if _renewing:  # a renewal was itself interrupted: finish it, then call the new kernel
            _renew()
            return _current(disp)  # numba calls what its compile step returns
        wanted = parallel_of is None or _parallel_wanted or parallel_of.allowed
        if not wanted and not _in_cache(disp, args):
            raise _NotCached(what)
        observer = _observer
        swallowed = _watch_unraisable()
        _local.compiling = True
        start = time.perf_counter()
        try:
            if observer is not None:
                observer.compile_started(what, typical)
            result = compile_for_args(*args, **kws)
        except BaseException as exc:
            _renew()
            if swallowed:
                raise swallowed[0].with_traceback(None) from exc
            raise
        finally:
            _local.compiling = False
            _unwatch_unraisable()
            if observer is not None:
                observer.compile_finished(what, time.perf_counter() - start)
        if swallowed:
            _renew()
            raise swallowed[0].with_traceback(None)
        return result

    return guarded


def _watch_unraisable() -> list[BaseException]:
    """From now until :func:`_unwatch_unraisable`, a KeyboardInterrupt (or any exception)
    that a ctypes callback of numba's swallows on this thread is kept in the returned list
    instead of printed as "Exception ignored"."""
    global _hook_users, _hook_previous
    kept: list[BaseException] = []
    with _lock:
        if _hook_users == 0:
            _hook_previous = sys.unraisablehook
            sys.unraisablehook = _keep_unraisable
        _hook_users += 1
        _swallowed[threading.get_ident()] = kept
    return kept


def _unwatch_unraisable() -> None:
    global _hook_users
    with _lock:
        _swallowed.pop(threading.get_ident(), None)
        _hook_users -= 1
        if _hook_users == 0 and sys.unraisablehook is _keep_unraisable:
            sys.unraisablehook = _hook_previous or sys.__unraisablehook__


def _keep_unraisable(info: Any) -> None:
    exc = info.exc_value
    from_callback = "ctypes callback" in (info.err_msg or "")
    kept = _swallowed.get(threading.get_ident())
    if kept is not None and (isinstance(exc, KeyboardInterrupt) or from_callback):
        kept.append(exc)
        return
    (_hook_previous or sys.__unraisablehook__)(info)


def _in_cache(disp: Any, args: tuple[Any, ...]) -> bool:
    """Whether numba's on-disk cache has ``disp`` compiled for ``args``' types (read only)."""
    try:
        sig = tuple(disp.typeof_pyval(a) for a in args)
        cache = disp._cache
        if not cache._enabled:
            return False
        key = cache._index_key(sig, disp.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:  # pragma: no cover - another numba: assume it is cached (compile)
        return True


def _renew() -> None:
    """After an exception escaped a compile: every kernel gets new dispatchers (see the
    module docstring), and every kernel module's names are bound to them."""
    global _renewing
    from numba.core.compiler_lock import global_compiler_lock

    _renewing = True  # until every kernel has its new dispatchers
    with _lock, global_compiler_lock:
        old = {id(k.compiled): k for k in _kernels if k.compiled is not None}
        for kernel in _kernels:
            previous = kernel.compiled
            _compile(kernel, _numba)
            if isinstance(previous, ParallelKernel) and isinstance(kernel.compiled, ParallelKernel):
                kernel.compiled.allowed = previous.allowed
        _rebind({key: k.compiled for key, k in old.items()})
        _renewing = False


def _current(disp: Any) -> Any:
    """The callable that now stands for the kernel whose (old) dispatcher is ``disp``."""
    for kernel in _kernels:
        new = kernel.compiled
        if isinstance(new, ParallelKernel):
            for part in (new.parallel, new.serial):
                if part.py_func.__qualname__ == disp.py_func.__qualname__:
                    return part
        elif new is not None and new.py_func is disp.py_func:
            return new
    return disp  # pragma: no cover - not a flightmix kernel


def _rebind(renewed: dict[int, Any] | None = None) -> None:
    """Every name of a flightmix module that holds a kernel (or, after :func:`_renew`, an old
    dispatcher of one) now holds the compiled one: numba, compiling a kernel that calls
    another, finds a dispatcher there, not a Kernel."""
    renewed = renewed or {}
    for name, module in list(sys.modules.items()):
        if name != "flightmix" and not name.startswith("flightmix."):
            continue
        space = getattr(module, "__dict__", {})
        for attr, value in list(space.items()):
            if isinstance(value, Kernel) and value.compiled is not None:
                space[attr] = value.compiled
            elif id(value) in renewed:  # the old objects are alive: their ids are theirs
                space[attr] = renewed[id(value)]


def set_compile_observer(observer: CompileObserver | None) -> CompileObserver | None:
    """Install ``observer`` (None: none) to be told of compiles; returns the previous one."""
    global _observer
    previous, _observer = _observer, observer
    return previous


def compile_parallel(wanted: bool = True) -> None:
    """Whether the parallel code of ``parallel=True`` kernels is compiled when first needed
    (``flightmix warmup`` turns it on); off, their serial twins run until it is cached."""
    global _parallel_wanted
    _parallel_wanted = wanted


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

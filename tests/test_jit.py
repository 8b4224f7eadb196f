"""flightmix.jit: numba loaded once, without importing scipy.linalg at every start."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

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


@pytest.mark.skipif(not jit.HAVE_JIT, reason="numba is not in use")
def test_single_mixes_run_before_numba_loads_and_the_next_one_loads_it() -> None:
    out = _run(
        "import sys, flightmix\n"
        "from flightmix import jit\n"
        "jit.INTERPRETED_CALLS = 3\n"
        "m = flightmix.Mixer({'PRIMARY_MIXER': 2})\n"
        "seen = []\n"
        "for _ in range(4):\n"
        "    seen.append('numba' in sys.modules)\n"
        "    m.mix([0, 0, -0.5, 0.1, 0, 0])\n"
        "seen.append('numba' in sys.modules)\n"
        "import flightmix.firmware._kernel as k\n"
        "print(seen, type(k.mix_row).__name__, type(k.mix_one_compiled).__name__)\n"
    )
    assert out == "[False, False, False, False, True] CPUDispatcher CPUDispatcher"


@pytest.mark.skipif(not jit.HAVE_JIT, reason="numba is not in use")
def test_a_check_and_a_single_mix_on_the_command_line_do_not_load_numba() -> None:
    params = Path(__file__).resolve().parents[1] / "examples" / "params" / "quad_x.yaml"
    out = _run(
        "import sys\n"
        "from flightmix.cli import main\n"
        f"codes = [main(['check', {str(params)!r}]),\n"
        "         main(['mix', '--mixer', 'quad_x', '--u', '0,0,-0.5,0,0,0', '--json'])]\n"
        "print(codes, 'numba' in sys.modules)\n"
    )
    assert out.splitlines()[-1] == "[0, 0] False"


@pytest.mark.skipif(not jit.HAVE_JIT, reason="numba is not in use")
def test_kernels_of_a_module_imported_after_numba_loaded_are_compiled() -> None:
    out = _run(
        "import sys, numpy as np, flightmix\n"
        "flightmix.Mixer({'PRIMARY_MIXER': 2}).mix_batch(np.zeros((3, 6)))\n"
        "fresh = [m for m in sys.modules if m.startswith('flightmix.logs._csvformat')]\n"
        "from flightmix.logs import _csvformat as csvformat\n"
        "b = flightmix.Mixer({'PRIMARY_MIXER': 2}).mix_batch(np.zeros((3, 6)))\n"
        "text = b''.join(csvformat.RowFormatter().format(b.raw, b.pwm_us))\n"
        "print(fresh, type(csvformat.format_kernel).__name__, text.count(b'\\n'))\n"
    )
    assert out == "[] ParallelKernel 3"


@pytest.mark.skipif(not jit.HAVE_JIT, reason="numba is not in use")
def test_extreme_commands_mix_without_numpy_warnings_before_and_after_numba_loads() -> None:
    """Interpreted, the kernel overflows to inf as the compiled one does, silently (a warning
    on stderr would be a second line after a command's output)."""
    out = _run(
        "import warnings, numpy as np, flightmix\n"
        "from flightmix import jit\n"
        "warnings.simplefilter('error')\n"
        "cases = [([3e38, 3e38, -3e38, 3e38, 3e38, 3e38], {}), ([-3.4e38] * 6, {}),\n"
        "         ([3e38, 0, -3e38, 0, 0, 3e38], {'battery_voltage': 1e-30}),\n"
        "         ([0, 0, -3e38, 0, 0, 0], {'battery_voltage': 3e38, 'rho': 3e38})]\n"
        "plain = flightmix.Mixer({'PRIMARY_MIXER': 2})\n"
        "model = flightmix.Mixer({'PRIMARY_MIXER': 2, 'USE_MOTOR_PARAM': 1})\n"
        "def run():\n"
        "    outs = [m.mix(u, **kw) for m in (plain, model) for u, kw in cases]\n"
        "    return [(o.raw.view(np.uint32).tolist(), o.pwm_us.tolist()) for o in outs]\n"
        "before = run()\n"
        "assert not jit.loaded()\n"
        "jit.load()\n"
        "print(before == run())\n"
    )
    assert out == "True"


@pytest.mark.skipif(not jit.HAVE_JIT, reason="numba is not in use")
def test_warm_up_compiles_the_single_mix_too() -> None:
    out = _run(
        "from flightmix.logs._replay import warm_up\n"
        "import flightmix.firmware._kernel as k\n"
        "names = [name for name, _ in warm_up(include_readonly=False)]\n"
        "print(names[:2], len(k.mix_one_compiled.signatures))\n"
    )
    assert out == "['load numba', 'mix (one command)'] 1"


@pytest.mark.skipif(not jit.HAVE_JIT, reason="numba is not in use")
def test_parallel_code_and_its_serial_twin_give_the_same_bits() -> None:
    """Unless it is cached, a ``parallel=True`` kernel runs its serial twin: the batch mixer's
    is the serial batch kernel, the CSV formatter's a copy compiled without ``parallel``."""
    import numpy as np

    import flightmix
    from flightmix.firmware import _kernel as k
    from flightmix.logs import _csvformat as csvformat

    jit.load()
    rng = np.random.default_rng(7)
    cmds = rng.uniform(-1.0, 1.0, (5000, 6)).astype(np.float32)
    mixer = flightmix.Mixer({"PRIMARY_MIXER": 2})
    jit.compile_parallel(True)
    try:
        par = mixer.mix_batch(cmds, parallel=True)
        par_text = b"".join(csvformat.RowFormatter().format(par.raw, par.pwm_us))
    finally:
        jit.compile_parallel(False)
    mixers, formatter = k.mix_many_parallel, csvformat.format_kernel
    assert isinstance(mixers, jit.ParallelKernel) and isinstance(formatter, jit.ParallelKernel)
    assert mixers.parallel.signatures and formatter.parallel.signatures  # the parallel code ran
    assert mixers.serial is k.mix_many_serial
    ser = mixer.mix_batch(cmds, parallel=False)
    assert ser.raw.tobytes() == par.raw.tobytes() and ser.pwm_us.tobytes() == par.pwm_us.tobytes()
    try:
        csvformat.format_kernel = formatter.serial
        ser_text = b"".join(csvformat.RowFormatter().format(ser.raw, ser.pwm_us))
    finally:
        csvformat.format_kernel = formatter
    assert formatter.serial.signatures and ser_text == par_text
    assert ser_text.count(b"\n") == 5000


class _Stream:
    def __init__(self, tty: bool) -> None:
        self.text: list[str] = []
        self.tty = tty

    def write(self, text: str) -> int:
        self.text.append(text)
        return len(text)

    def flush(self) -> None:
        pass

    def isatty(self) -> bool:
        return self.tty


@pytest.mark.skipif(not jit.HAVE_JIT, reason="numba is not in use")
@pytest.mark.parametrize("tty", [False, True], ids=["pipe", "terminal"])
def test_a_slow_compile_prints_one_line_and_a_fast_one_nothing(
    tty: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The observer the command line installs, on a kernel compiled for the test: a compile
    longer than DELAY_S gets one line (rewritten in place on a terminal), a shorter one (a
    cache load) nothing; the library itself prints nothing."""
    import time

    import numpy as np

    from flightmix.cli._common import CompileNotes

    jit.load()
    assert jit.njit is not None

    def slow_square(x: float) -> float:
        return x * x

    def fast_cube(x: float) -> float:
        return x * x * x

    slow = jit.njit()(slow_square)
    fast = jit.njit()(fast_cube)
    monkeypatch.delenv("FLIGHTMIX_COMPILE_NOTES", raising=False)  # conftest sets it to 0
    stream = _Stream(tty)
    notes = CompileNotes(stream)
    monkeypatch.setattr(CompileNotes, "TICK_S", 0.05)
    original = notes.compile_started

    def slower(what: str, typical: float | None) -> None:  # the toy compiles in 0.1 s
        original(what, typical)
        if what.endswith("slow_square"):
            time.sleep(0.5)

    monkeypatch.setattr(notes, "compile_started", slower)
    previous = jit.set_compile_observer(notes)
    try:
        notes.DELAY_S = 30.0  # however loaded the machine is
        assert fast(np.float64(2.0)) == 8.0
        assert stream.text == []  # a compile under DELAY_S: nothing
        notes.DELAY_S = 0.2
        assert slow(3.0) == 9.0
        assert slow(4.0) == 16.0  # compiled already: not even a compile
        notes.finish()
    finally:
        jit.set_compile_observer(previous)
    text = "".join(stream.text)
    assert "slow_square" in text and "once after an install" in text
    assert "fast_cube" not in text
    if tty:
        assert text.startswith("\r") and text.endswith("\n") and text.count("\n") == 1
        assert text.count("\r") >= 3  # updated while it compiled
    else:
        assert "\r" not in text and text.count("\n") == 1


@pytest.mark.skipif(not jit.HAVE_JIT, reason="numba is not in use")
def test_a_cold_first_replay_says_what_it_compiles_once_and_a_cached_one_nothing(
    tmp_path: Path,
) -> None:
    import os

    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "FLIGHTMIX_"))}
    cache = tmp_path / "cache"
    env["NUMBA_CACHE_DIR"] = str(cache)
    log = Path(__file__).resolve().parents[1] / "examples" / "commands.csv"
    args = ["mix", "--mixer", "quad_x", "--input", str(log), "--output", str(tmp_path / "o.csv")]
    # The cached run loads in milliseconds of CPU what the cold run compiled, but on a machine
    # whose cores are busy (the suite's other worker, anything else) that can last longer than
    # the notes' 1 s of wall time: it waits 30 s before a note (DELAY_S, however loaded the
    # machine is), and numba's cache itself shows that it compiled nothing.
    patient = (
        "import sys\n"
        "from flightmix.cli._common import CompileNotes\n"
        "from flightmix.cli import main\n"
        "CompileNotes.DELAY_S = 30.0\n"
        "sys.exit(main(sys.argv[1:]))\n"
    )
    runs = []
    for start, extra in ((["-m", "flightmix"], []), (["-c", patient], ["--force"])):
        proc = subprocess.run(
            [sys.executable, *start, *args, *extra],
            capture_output=True, text=True, env=env, check=False,
        )  # fmt: skip
        assert proc.returncode == 0, proc.stderr
        runs.append(proc.stderr.splitlines())
        if not extra:  # what the cold run compiled into numba's cache
            saved = {p: p.stat().st_mtime_ns for p in cache.rglob("*") if p.is_file()}
    cold, cached = runs
    notes = [line for line in cold if "compiling" in line]
    assert len(notes) == 1, cold
    assert "the batch mixer" in notes[0] and "once after an install" in notes[0]
    assert "\r" not in "".join(cold)
    assert not [line for line in cached if "compil" in line], cached
    assert saved and {p: p.stat().st_mtime_ns for p in cache.rglob("*") if p.is_file()} == saved

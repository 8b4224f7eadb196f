"""An interrupt during numba's first compile leaves every kernel usable (flightmix.jit).

One child process with a fresh numba cache interrupts the first compile of each kernel family:
the mixer, the CSV formatter of a replay, the simulator's physics, the firmware controller and
the PX4 allocator. Two of the five interrupts are raised where numba's C callbacks swallow them
(the object-code hook of a library: before the fix the call raised "RuntimeError: no compiled
object yet for <Library ...>", or the interrupt was lost), three at the start of a nested
compile (a numba event listener). Each interrupted call must raise KeyboardInterrupt; the next
call must work, and everything the process then computes (a batch mix, a replayed CSV, a
simulated hover, an allocation) must equal, bit for bit, what the same code computes as plain
Python (FLIGHTMIX_NO_JIT=1) in another process.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from flightmix import jit

ROOT = Path(__file__).resolve().parents[1]

#: The work both children do; ``interrupt(name)`` is called before each family's first use.
WORKLOAD = r"""
import dataclasses, json, sys
from pathlib import Path
import numpy as np
import flightmix
from flightmix.design import design_mixer
from flightmix.formats._flightmix_file import load_airframe
from flightmix.logs._replay import replay
from flightmix.sim import builtin_scenario, simulate
from flightmix.alloc._strategies import strategy

folder = Path(sys.argv[1])
out = {}
seen = []

def attempt(family, fn):
    # Call fn until it returns; every failure must be a KeyboardInterrupt we raised.
    for _ in range(4):
        try:
            return fn()
        except KeyboardInterrupt:
            seen.append(family)
    raise AssertionError(f"{family}: still interrupted")

rng = np.random.default_rng(22)
cmds = np.zeros((3000, 6), np.float32)
cmds[:, 2] = rng.uniform(-1.0, 0.0, 3000)
cmds[:, 3:6] = rng.uniform(-0.3, 0.3, (3000, 3))
mixer = flightmix.Mixer(flightmix.load_params(sys.argv[2] + "/examples/params/quad_x.yaml"))
interrupt("mixer")
batch = attempt("mixer", lambda: mixer.mix_batch(cmds))
out["mix_raw"] = batch.raw.copy()
out["mix_pwm"] = batch.pwm_us.copy()

src = folder / "cmds.csv"
np.savetxt(src, cmds, fmt="%.9g", delimiter=",", header="Fx,Fy,Fz,Qx,Qy,Qz", comments="")
dest = folder / ("out-" + MODE + ".csv")
interrupt("logs")
def replayed():
    try:
        return replay(mixer, src, dest)
    except KeyboardInterrupt:
        assert not dest.exists(), "an interrupted replay left its output"
        raise
attempt("logs", replayed)
out["replay"] = np.frombuffer(dest.read_bytes(), np.uint8)

airframe = load_airframe(sys.argv[2] + "/examples/airframes/quad_x.yaml")
params = design_mixer(airframe).params
scenario = dataclasses.replace(builtin_scenario("hover"), duration_s=0.3)
interrupt("physics")
interrupt("controller")
flight = attempt("physics", lambda: simulate(params, airframe, scenario))
for name in ("raw", "omega_rad_s", "position_m", "euler_rad", "rates_rad_s"):
    out["sim_" + name] = np.asarray(getattr(flight, name))

table = flightmix.firmware._canned.canned_mixer("quad_x")
b = np.linalg.pinv(table.matrix[:6, :4].astype(np.float64).T)
px4 = strategy("px4", b, np.zeros(4), np.ones(4))
wanted = np.array([[-0.5, 0.1, 0.0, 0.0], [-0.9, 0.4, -0.3, 0.2], [-0.1, 0.0, 0.0, 0.3]])
interrupt("alloc")
out["px4"] = np.array([attempt("alloc", lambda w=w: px4.allocate(w)).commands for w in wanted])
np.savez(folder / (MODE + ".npz"), **out)
assert not globals().get("armed"), f"interrupts that never fired: {armed}"
print(json.dumps(seen))
"""

#: In the compiled child: which kernel's first compile each family's interrupt hits, and how.
INTERRUPTS = r"""
import numba.core.event as ev
from numba.core import codegen
MODE = "jit"
targets = {
    "mixer": ("hook", "_mix_block"),  # swallowed by numba's callback, as in the bug report
    "logs": ("event", "flightmix.logs._csvformat._format_all_threads"),
    "physics": ("event", "flightmix.sim._physics._derivative"),
    "controller": ("hook", "_torques"),
    "alloc": ("event", "flightmix.alloc._kernels._desat"),
}
armed = {}

def interrupt(family):
    how, name = targets[family]
    armed[name] = how

class Interrupter(ev.Listener):
    def on_start(self, event):
        f = event.data["dispatcher"].py_func
        full = f.__module__ + "." + f.__qualname__
        for name, how in list(armed.items()):
            if how == "event" and full.startswith(name):
                del armed[name]
                raise KeyboardInterrupt
    def on_end(self, event):
        pass

ev.register("numba:compile", Interrupter())
hook = codegen.CPUCodeLibrary._object_compiled_hook.__func__

def interrupting_hook(cls, ll_module, buf):
    library = getattr(ll_module, "_CPUCodeLibrary__library", None)
    for name, how in list(armed.items()):
        if how == "hook" and library is not None and library.name == name:
            del armed[name]
            raise KeyboardInterrupt  # inside a ctypes callback: swallowed there
    return hook(cls, ll_module, buf)

codegen.CPUCodeLibrary._object_compiled_hook = classmethod(interrupting_hook)
"""

PLAIN = 'MODE = "py"\ndef interrupt(family):\n    pass\n'


def _child(code: str, folder: Path, env: dict[str, str]) -> list[str]:
    proc = subprocess.run(
        [sys.executable, "-c", code, str(folder), str(ROOT)],
        capture_output=True, text=True, env=env, check=False, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "no compiled object" not in proc.stderr
    seen: list[str] = json.loads(proc.stdout.strip().splitlines()[-1])
    return seen


@pytest.mark.skipif(not jit.HAVE_JIT, reason="numba is not in use")
def test_interrupted_first_compiles_leave_every_kernel_family_working(tmp_path: Path) -> None:
    base = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "FLIGHTMIX_"))}
    jitted = {**base, "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    seen = _child(INTERRUPTS + WORKLOAD, tmp_path, jitted)
    # Every family was interrupted once, and each interrupt reached the caller as itself.
    assert sorted(seen) == ["alloc", "logs", "mixer", "physics", "physics"]
    _child(PLAIN + WORKLOAD, tmp_path, {**base, "FLIGHTMIX_NO_JIT": "1"})
    got, want = np.load(tmp_path / "jit.npz"), np.load(tmp_path / "py.npz")
    assert sorted(got.files) == sorted(want.files)
    for name in want.files:
        assert got[name].dtype == want[name].dtype, name
        assert got[name].shape == want[name].shape, name
        assert got[name].tobytes() == want[name].tobytes(), name
    assert want["replay"].size > 3000 * 28  # the replayed CSV is there, one row per command

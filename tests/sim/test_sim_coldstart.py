"""What a cold first ``flightmix sim`` compiles: the simulator's thrust table (101 single mixes
and steady rotor speeds) runs before any kernel needs numba, so it must not load numba (which
made the single mix compile on its own, 5 to 8 s, before the physics compiled the same mixing
loop again); the Python steady speed gives the compiled kernel's bits."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from flightmix import jit
from flightmix.formats._flightmix_file import load_airframe
from flightmix.model import _actuator_tables as tb
from flightmix.sim import _physics as ph
from flightmix.sim._vehicle import sim_vehicle

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.skipif(not jit.HAVE_JIT, reason="numba is not in use")
def test_the_thrust_table_does_not_load_numba() -> None:
    code = (
        "import sys\n"
        "from flightmix import jit\n"
        "from flightmix.design import design_mixer\n"
        "from flightmix.formats._flightmix_file import load_airframe\n"
        "from flightmix.firmware._mixer import Mixer\n"
        "from flightmix.sim import _altitude_hold as hold, _loop as loop\n"
        "from flightmix.sim._board import board_controller\n"
        "from flightmix.sim._vehicle import sim_vehicle\n"
        f"af = load_airframe({str(ROOT / 'examples/airframes/quad_x.yaml')!r})\n"
        "params = design_mixer(af).params\n"
        "veh = sim_vehicle(af)\n"
        "values = loop._as_float_map_full(params)\n"
        "mixer = Mixer(params)\n"
        "board = board_controller(values, veh.rho)\n"
        "thrust, throttle = hold.thrust_table(mixer, board, values, veh)\n"
        "print(jit.loaded(), 'numba' in sys.modules, len(thrust), round(float(thrust[-1]), 3))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=False, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    loaded, imported, rows, top = proc.stdout.split()
    assert (loaded, imported) == ("False", "False")
    assert int(rows) > 50 and float(top) > 50.0  # a real table: RC_MAX_THR 0.7 of 84.7 N


@pytest.mark.skipif(not jit.HAVE_JIT, reason="numba is not in use")
def test_python_steady_speed_has_the_kernel_bits() -> None:
    veh = sim_vehicle(load_airframe(ROOT / "examples/airframes/quad_x.yaml"))
    rot = veh.rotors.copy()
    jit.load()
    kernel = ph._omega_ss  # the compiled root, once numba is loaded
    assert kernel is not ph._omega_ss_py
    volts = np.concatenate([[0.0, rot[0, tb.R_C], -1.0], np.linspace(0.01, 16.8, 400)])
    for a in (rot[0, tb.R_A], 0.0):  # the quadratic and the linear (a = 0) branch
        rot[0, tb.R_A] = a
        got = np.array([ph.steady_omega(rot, 0, float(v)) for v in volts])
        want = np.array([kernel(rot, 0, float(v)) for v in volts])
        assert np.array_equal(got.view(np.uint64), want.view(np.uint64))
        assert got[0] == 0.0 and got[-1] > 100.0

"""The firmware's ``Controller``: five PIDs, throttle scaling with ``max_thrust``, equilibrium
torques (``docs/firmware/controller.md`` §7).

:class:`Controller` holds the gains (cached at init and re-init), the dynamic PID state (never
reset, §7.1) and the last output; :mod:`flightmix.firmware._controller_kernel` does the per-cycle
float32 arithmetic. Parameters come from a :class:`~flightmix.params.ParamSet`-like
mapping of current values (the schema's names and types).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from flightmix.firmware import _controller_kernel as ck
from flightmix.firmware._f32 import round_f32
from flightmix.jit import HAVE_JIT
from flightmix.model import RotorModel
from flightmix.params import ParamValue

#: Parameters whose change re-runs the controller init (reference §3, §7.6).
REINIT_PARAMS: frozenset[str] = frozenset(
    [
        f"PID_{axis}_{kind}_{term}"
        for axis, kind in (
            ("ROLL", "RATE"),
            ("PITCH", "RATE"),
            ("YAW", "RATE"),
            ("ROLL", "ANG"),
            ("PITCH", "ANG"),
        )
        for term in "PID"
    ]
    + [
        "PID_TAU",
        "MOTOR_RESISTANCE",
        "PROP_DIAMETER",
        "PROP_CT",
        "MOTOR_KV",
        "NO_LOAD_CURRENT",
        "BATT_VOLT_MAX",
        "NUM_MOTORS",
        "RC_MAX_THR",
    ]
)

#: Parameters the controller reads live (every use).
LIVE_PARAMS: frozenset[str] = frozenset(
    ["RC_MAX_THR", "USE_MOTOR_PARAM", "X_EQ_TORQUE", "Y_EQ_TORQUE", "Z_EQ_TORQUE"]
)

#: Gain parameter prefix of each PID, in :data:`controller_kernel.PID_NAMES` order.
_GAIN_PREFIX = ("PID_ROLL_ANG", "PID_ROLL_RATE", "PID_PITCH_ANG", "PID_PITCH_RATE", "PID_YAW_RATE")

_FOUR_PI_SQ = 4.0 * math.pi * math.pi


f32 = round_f32


def _div(num: float, den: float) -> float:
    """IEEE double division (a zero denominator gives +-inf or NaN instead of raising)."""
    if den != 0.0:
        return num / den
    if num != num or num == 0.0:
        return math.nan
    return math.copysign(math.inf, num) * math.copysign(1.0, den)


def _sqrt(x: float) -> float:
    return math.sqrt(x) if x >= 0.0 else math.nan


def max_thrust(params: Mapping[str, ParamValue], rho: float) -> float:
    """The controller's ``max_thrust`` (N), exactly as the firmware computes it (§7.3).

    The steady-state speed of one motor at BATT_VOLT_MAX from the motor + propeller torque
    balance, then the thrust of NUM_MOTORS such propellers, in the firmware's mix of float and
    double arithmetic. ``rho`` is the air density (kg/m^3) as the float the sensors hold.

    >>> from flightmix.params import SCHEMA
    >>> defaults = {n: s.default for n, s in SCHEMA.items()}
    >>> round(max_thrust(defaults, f32(1.225)), 3)
    292.279
    """
    rotor = RotorModel.from_params(params, rho)  # the one mapping; the float32 root is the board's
    r, d, cq, ct = rotor.resistance_ohm, rotor.diameter_m, rotor.cq, rotor.ct
    kv, i0 = rotor.kv_v_s_per_rad, rotor.no_load_current_a
    v = float(params["BATT_VOLT_MAX"])
    n = int(params["NUM_MOTORS"])
    with np.errstate(all="ignore"):
        a = f32(_div(f32(r * rho) * d**5.0 * cq, _FOUR_PI_SQ * kv))
        b = kv
        c = f32(f32(i0 * r) - v)
        disc = b * b - f32(f32(4.0 * a) * c)
        omega = f32(_div(-b + _sqrt(disc), f32(2.0 * a)))
        return f32(rho * d**4.0 * ct * (omega * omega) / _FOUR_PI_SQ * n)


class Controller:
    """The firmware's attitude controller (``Controller``), reference §7.

    Parameters
    ----------
    params
        Current parameter values by name (every name the controller reads; a full schema dict).
    rho
        Air density (kg/m^3) at init, as the sensor module's float.
    """

    def __init__(self, params: Mapping[str, ParamValue], rho: float) -> None:
        self.buf: NDArray[np.float32] = np.zeros(ck.BUF_SIZE, dtype=np.float32)
        self.rho = f32(rho)
        self.reinit(params)
        self.update_live(params)

    # -- parameters -------------------------------------------------------------------------------
    def reinit(self, params: Mapping[str, ParamValue]) -> None:
        """Re-run init (§7.2): gains and tau reloaded, max_thrust recomputed; PID state kept."""
        buf = self.buf
        tau = float(params["PID_TAU"])
        for j, prefix in enumerate(_GAIN_PREFIX):
            g = ck.G0 + 4 * j
            buf[g] = params[prefix + "_P"]
            buf[g + 1] = params[prefix + "_I"]
            buf[g + 2] = params[prefix + "_D"]
            buf[g + 3] = tau
        buf[ck.L_MAX_THRUST] = max_thrust(params, self.rho)

    def update_live(self, params: Mapping[str, ParamValue]) -> None:
        """Copy the live parameters (read at every use by the firmware) into the kernel buffer."""
        buf = self.buf
        buf[ck.L_MAX_THR] = params["RC_MAX_THR"]
        buf[ck.L_EQ] = params["X_EQ_TORQUE"]
        buf[ck.L_EQ + 1] = params["Y_EQ_TORQUE"]
        buf[ck.L_EQ + 2] = params["Z_EQ_TORQUE"]
        buf[ck.L_USE_MOTOR] = 1.0 if int(params["USE_MOTOR_PARAM"]) != 0 else 0.0

    # -- state ------------------------------------------------------------------------------------
    @property
    def max_thrust(self) -> float:
        """The cached max_thrust (N): THROTTLE forces are scaled by it if USE_MOTOR_PARAM != 0."""
        return float(self.buf[ck.L_MAX_THRUST])

    @property
    def u(self) -> NDArray[np.float32]:
        """The last output u[0..9] (a view; held when no control cycle runs)."""
        return self.buf[ck.U0 : ck.U0 + 10]

    def pid_state(self) -> dict[str, tuple[float, float, float]]:
        """Each PID's (integrator, differentiator, prev_x), by name."""
        s = self.buf[ck.S0 : ck.S0 + 15].tolist()
        return {name: (s[3 * j], s[3 * j + 1], s[3 * j + 2]) for j, name in enumerate(ck.PID_NAMES)}

    # -- running ----------------------------------------------------------------------------------
    def run(
        self, diff_us: int, armed: bool, state: tuple[float, float, float, float, float]
    ) -> tuple[float, ...]:
        """One control cycle on the combined command in :attr:`buf`, with IMU time difference
        ``diff_us`` >= 0 (us); returns (dt (s), u0, ..., u9)."""
        roll, pitch, p, q, r = state
        if HAVE_JIT:
            return ck.control_cycle(diff_us, armed, roll, pitch, p, q, r, self.buf)
        with np.errstate(all="ignore"):  # pragma: no cover - without numba
            return ck.control_cycle(diff_us, armed, roll, pitch, p, q, r, self.buf)

    def equilibrium_torques(
        self, types: Sequence[int], values: Sequence[float]
    ) -> tuple[float, float, float]:
        """The torques of the §7.7 capture for command ``types``/``values`` (the RC record)."""
        t = np.array(types, dtype=np.float32)
        v = np.array(values, dtype=np.float32)
        with np.errstate(all="ignore"):
            return ck.capture_torques(t, v, self.buf)

    def set_command(self, types: Sequence[int], values: Sequence[float]) -> None:
        """Make ``types``/``values`` the combined command the next cycles read."""
        buf = self.buf
        buf[ck.T0 : ck.T0 + 10] = types
        buf[ck.V0 : ck.V0 + 10] = values

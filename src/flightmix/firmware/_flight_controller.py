"""The firmware's RC -> command manager -> controller path as one object: :class:`FlightController`.

This is the public API of the firmware-equivalent controller (reference
``docs/firmware/controller.md``). One :meth:`FlightController.step` is one firmware loop iteration:

* ``loop_order="firmware"`` (default): the controller runs first on the *previous* iteration's
  combined command, then the offboard message, the RC frame and the command manager are
  processed (§2: one iteration of command latency, as on the board);
* ``loop_order="corpus"``: the reference corpus's order (§13): command path first, then the
  controller, within the same step.

The output ``u[0..9]`` (Fx, Fy, Fz, Qx, Qy, Qz, u6..u9; forces in N or throttle fractions, torques
normalised or N m, as the mixer expects) and ``override`` feed
:meth:`flightmix.firmware._mixer.Mixer.mix`.

Example
-------
>>> fc = FlightController({"FAILSAFE_THR": 0.0, "TAKE_MIN_THR": 0})
>>> fc.arm()
>>> state = StateEstimate(roll=0.0, pitch=0.0, p=0.0, q=0.0, r=0.0)
>>> off = OffboardCommand(mode=2, u=(0, 0, 0.5, 0.1, 0, 0, 0, 0, 0, 0))
>>> rc = RCFrame.centred()
>>> _ = fc.step(2_000_000, state=state, rc=rc, offboard=off)
>>> out = fc.step(2_002_000, state=state, rc=rc)
>>> out.ran, round(out.u[2], 6), round(out.u[3], 6)   # Fz = -0.5 * RC_MAX_THR; roll P term
(True, -0.35, 0.015)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, Literal

import numpy as np

from flightmix.errors import ArmingError, ControllerInputError, ParamError
from flightmix.firmware import _controller_kernel as ck
from flightmix.firmware._command_manager import (
    ERROR_INVALID_FAILSAFE,
    FAILSAFE_PARAMS,
    N_CHANNELS,
    CommandManager,
)
from flightmix.firmware._controller import LIVE_PARAMS, REINIT_PARAMS, Controller, f32
from flightmix.firmware._controller_io import (
    CommandRecord,
    OffboardCommand,
    RCFrame,
    StateEstimate,
    StepOutput,
)
from flightmix.firmware._f32 import round_f32_list
from flightmix.firmware._rc import (
    N_RC_CHANNELS,
    RC_FOUND,
    RC_LOST,
    REQUEST_ARM,
    REQUEST_DISARM,
    STICK_PARAMS,
    SWITCH_PARAMS,
    RCInput,
)
from flightmix.jit import HAVE_JIT
from flightmix.model import DEFAULT_AIR_DENSITY
from flightmix.params import SCHEMA, ParamSet, ParamValue, coerce_value, spec_of

__all__ = [
    "ANGLE",
    "ERROR_INVALID_FAILSAFE",
    "ERROR_TIME_GOING_BACKWARDS",
    "PASSTHROUGH",
    "RATE",
    "THROTTLE",
    "CommandRecord",
    "FlightController",
    "OffboardCommand",
    "RCFrame",
    "StateEstimate",
    "StepOutput",
]

RATE = ck.RATE
ANGLE = ck.ANGLE
THROTTLE = ck.THROTTLE
PASSTHROUGH = ck.PASSTHROUGH

#: Error bit raised when an IMU timestamp goes backwards (§9).
ERROR_TIME_GOING_BACKWARDS = 0x10
ERROR_NAMES: Mapping[int, str] = {
    ERROR_INVALID_FAILSAFE: "INVALID_FAILSAFE (FAILSAFE_THR outside [0, 1])",
    ERROR_TIME_GOING_BACKWARDS: "TIME_GOING_BACKWARDS",
}

LoopOrder = Literal["firmware", "corpus"]


# -- the controller -------------------------------------------------------------------------------
class FlightController:
    """The firmware's RC handling, command manager and controller, fed one loop at a time.

    Parameters
    ----------
    params
        The board's parameters: a :class:`ParamSet` or a mapping name -> value (parsed by the
        schema's type for that name); absent parameters take the firmware default. Applied before
        init, like parameters loaded from storage.
    rho
        Air density (kg/m^3) the sensor module holds at init (used for ``max_thrust``).
    loop_order
        ``"firmware"`` (controller before the command path: one step of latency) or ``"corpus"``.
    state_machine
        If True (default) a stand-in for the firmware's state machine acts on RC events: the
        stick / switch gestures arm (refused while an error is set) and disarm, an RC frame lost
        while armed enters failsafe and a good one leaves it. If False, the flags change only
        through :meth:`arm`, :meth:`disarm`, :meth:`set_failsafe` or :meth:`set_flags`.

    Raises
    ------
    ParamError
        An unknown parameter name or a value that does not fit its type.
    """

    def __init__(
        self,
        params: ParamSet | Mapping[str, object] | None = None,
        *,
        rho: float = DEFAULT_AIR_DENSITY,
        loop_order: LoopOrder = "firmware",
        state_machine: bool = True,
    ) -> None:
        if loop_order not in ("firmware", "corpus"):
            raise ControllerInputError(
                f"loop_order: expected 'firmware' or 'corpus', got {loop_order!r}"
            )
        values: dict[str, ParamValue] = {n: s.default for n, s in SCHEMA.items()}
        if isinstance(params, ParamSet):
            values.update({n: params.value(n) for n in params if n in SCHEMA})
        elif params is not None:
            values.update(ParamSet.from_mapping(params).data)
        self._params = values
        self.loop_order: LoopOrder = loop_order
        self.state_machine = state_machine
        self.armed = False
        self.failsafe = False
        self.clock_ms = 0
        self._time_errors = 0
        self._prev_imu_us = 0
        self._state = (0.0, 0.0, 0.0, 0.0, 0.0)
        self._ran = False
        self._dt: float | None = None
        self._events: tuple[str, ...] = ()
        self.refusal: str | None = None
        self._rc = RCInput(values)
        self._ctrl = Controller(values, _finite(rho, "rho"))
        self._cm = CommandManager(values, self._rc, self._ctrl.set_command)
        self._u: tuple[float, ...] = (0.0,) * N_CHANNELS

    # -- parameters -------------------------------------------------------------------------------
    @property
    def params(self) -> Mapping[str, ParamValue]:
        """Every parameter's current value (read-only view)."""
        from types import MappingProxyType

        return MappingProxyType(self._params)

    def set_params(self, changes: Mapping[str, object]) -> None:
        """Set parameters through the firmware's set path: a value equal to the stored one
        (by value: 0.0 == -0.0) changes nothing; a changed one runs its triggers (§3)."""
        changed: set[str] = set()
        for name, raw in changes.items():
            spec = spec_of(name)
            try:
                value = coerce_value(spec.kind, raw)
            except ParamError as exc:
                raise ParamError(f"{name}: {exc}") from None
            if value != self._params[name]:
                self._params[name] = value
                changed.add(name)
        if not changed:
            return
        p = self._params
        if changed & REINIT_PARAMS:
            self._ctrl.reinit(p)
        if changed & LIVE_PARAMS:
            self._ctrl.update_live(p)
        if changed & FAILSAFE_PARAMS:
            self._cm.rebuild_failsafe(p)
        if changed & STICK_PARAMS:
            self._rc.remap_sticks(p)
        if changed & SWITCH_PARAMS:
            self._rc.remap_switches(p)

    def set_rho(self, rho: float) -> None:
        """A new air density (kg/m^3); the controller samples it at the next max_thrust
        recompute (a re-init trigger), as the firmware does."""
        self._ctrl.rho = f32(_finite(rho, "rho"))

    # -- state machine ----------------------------------------------------------------------------
    @property
    def errors(self) -> int:
        """Error bits: 0x80 invalid failsafe throttle, 0x10 time going backwards."""
        return self._cm.errors | self._time_errors

    def arming_refusal(self) -> str | None:
        """Why the board would refuse to arm now, or None if it would arm."""
        errors = self.errors
        if not errors:
            return None
        names = [text for bit, text in ERROR_NAMES.items() if errors & bit]
        return f"refusing to arm: error 0x{errors:02x} set ({', '.join(names)})"

    def arm(self) -> None:
        """Arm as the firmware allows it: refused while an error is set.

        Raises
        ------
        ArmingError
            An error is set, e.g. the default FAILSAFE_THR = -1 is outside [0, 1] (§11.19).
        """
        reason = self.arming_refusal()
        if reason is not None:
            self.refusal = reason
            raise ArmingError(reason)
        self.armed = True

    def disarm(self) -> None:
        """Disarm (the PID integrators are kept, §11.1)."""
        self.armed = False

    def set_failsafe(self, failsafe: bool) -> None:
        """Enter (True) or leave (False) failsafe, as the state machine does."""
        self.failsafe = bool(failsafe)

    def set_flags(self, *, armed: bool | None = None, failsafe: bool | None = None) -> None:
        """Set the state-machine flags directly, bypassing the arming checks (test harness)."""
        if armed is not None:
            self.armed = bool(armed)
        if failsafe is not None:
            self.failsafe = bool(failsafe)

    # -- commands ---------------------------------------------------------------------------------
    def calibrate_equilibrium_torques(self) -> bool:
        """The RC-calibration command (§7.7): if disarmed, add the torques the current RC record
        asks for to X/Y/Z_EQ_TORQUE and return True; if armed, do nothing and return False."""
        if self.armed:
            return False
        rec = self._cm.rc_record
        tx, ty, tz = self._ctrl.equilibrium_torques(rec.types, rec.values)
        p = self._params
        self.set_params(
            {
                "X_EQ_TORQUE": f32(tx + float(p["X_EQ_TORQUE"])),
                "Y_EQ_TORQUE": f32(ty + float(p["Y_EQ_TORQUE"])),
                "Z_EQ_TORQUE": f32(tz + float(p["Z_EQ_TORQUE"])),
            }
        )
        return True

    def inject_command(self, command: CommandRecord) -> None:
        """Replace the RC record and the combined command (test harness; §13 ``cmd``)."""
        self._cm.inject(
            [bool(a) for a in _ten(command.active, "active")],
            [int(t) for t in _ten(command.types, "types")],
            round_f32_list([float(v) for v in _ten(command.values, "values")]),
        )

    # -- the loop ---------------------------------------------------------------------------------
    def step(
        self,
        t_us: int,
        *,
        state: StateEstimate | Sequence[float] | None = None,
        rc: RCFrame | None = None,
        offboard: OffboardCommand | None = None,
        imu: bool = True,
    ) -> StepOutput:
        """One firmware loop iteration at board time ``t_us`` (us; also the IMU timestamp).

        Parameters
        ----------
        t_us
            Board clock and IMU timestamp (us, >= 0); the command manager's clock is
            ``t_us // 1000`` ms.
        state
            Estimator state: a :class:`StateEstimate` or (roll, pitch, p, q, r) in rad, rad/s.
            Kept until given again (initially all zero).
        rc
            An RC frame received in this iteration, if any.
        offboard
            An OFFBOARD_CONTROL message received in this iteration, if any.
        imu
            False: no IMU sample this iteration (no control cycle; output held).
        """
        if type(t_us) is int and t_us >= 0:  # fast path of begin_iteration
            self.clock_ms = (t_us // 1000) & 0xFFFFFFFF
            self._events = ()
        else:
            self.begin_iteration(t_us)
        if state is not None:
            if type(state) is tuple and len(state) == 5:
                self._state = state
            else:
                self._set_state(state)
        if self.loop_order == "firmware":
            self.run_controller(t_us, imu=imu)
            self._command_path(rc, offboard)
        else:
            self._command_path(rc, offboard)
            self.run_controller(t_us, imu=imu)
        return StepOutput(
            self._ran,
            self._dt,
            self._u,
            self._cm.rc_override,
            self.armed,
            self.failsafe,
            self._cm.errors | self._time_errors,
            self._events,
        )

    # -- the loop's phases (for harnesses that need their own order) -----------------------------
    def begin_iteration(self, t_us: int) -> None:
        """Start a loop iteration at board time ``t_us`` (us): set the clock, clear the events."""
        if type(t_us) is not int:
            if isinstance(t_us, bool) or not isinstance(t_us, int | np.integer):
                raise ControllerInputError(f"t_us: expected an integer (us), got {t_us!r}")
            t_us = int(t_us)
        if t_us < 0:
            raise ControllerInputError(f"t_us: expected a time >= 0 us, got {t_us}")
        self.clock_ms = (t_us // 1000) & 0xFFFFFFFF
        self._events = ()
        self._ran, self._dt = False, None

    def run_command_manager(self) -> None:
        """``CommandManager::run`` (§6.3) at the current clock."""
        self._cm.run(self.clock_ms, self.failsafe, self._params)

    def run_controller(self, t_us: int, *, imu: bool = True) -> bool:
        """The IMU time check (§9) and, if it passes, one control cycle; True if a cycle ran."""
        if imu:
            self._control(t_us)
        else:
            self._ran, self._dt = False, None
        return self._ran

    def set_state(self, state: StateEstimate | Sequence[float]) -> None:
        """The estimator state for the following cycles (kept until set again)."""
        self._set_state(state)

    def _set_state(self, state: StateEstimate | Sequence[float]) -> None:
        if isinstance(state, StateEstimate):
            self._state = (state.roll, state.pitch, state.p, state.q, state.r)
        else:
            if len(state) != 5:
                raise ControllerInputError(
                    f"state: expected (roll, pitch, p, q, r), got {len(state)} values"
                )
            roll, pitch, p, q, r = state
            self._state = (float(roll), float(pitch), float(p), float(q), float(r))

    def _command_path(self, rc: RCFrame | None, offboard: OffboardCommand | None) -> None:
        if offboard is not None:
            self.receive_offboard(offboard)
        if rc is not None:
            self.receive_rc(rc)
        self._cm.run(self.clock_ms, self.failsafe, self._params)

    def receive_offboard(self, msg: OffboardCommand) -> bool:
        """Store an offboard message (stamped with the current clock) without running the loop;
        False if its mode is unsupported (the message is discarded)."""
        u = round_f32_list([float(v) for v in msg.u[:N_CHANNELS]])
        u += [0.0] * (N_CHANNELS - len(u))
        valid = [bool(v) for v in msg.valid[:N_CHANNELS]]
        valid += [True] * (N_CHANNELS - len(valid))
        return self._cm.receive_offboard(int(msg.mode), u, valid, self.clock_ms)

    def receive_rc(self, frame: RCFrame) -> tuple[str, ...]:
        """Process an RC frame (§4) without running the loop; returns its events and, with the
        state-machine stand-in, acts on them."""
        values = frame.channel_values()
        if len(values) > N_RC_CHANNELS:
            raise ControllerInputError(f"rc: at most {N_RC_CHANNELS} channels, got {len(values)}")
        events = tuple(
            self._rc.receive(
                values,
                lost=frame.lost,
                failsafe=frame.failsafe,
                clock_ms=self.clock_ms,
                armed=self.armed,
                params=self._params,
            )
        )
        self._events = events
        if self.state_machine:
            for event in events:
                self._state_machine_event(event)
        return events

    def _state_machine_event(self, event: str) -> None:
        if event == RC_LOST and self.armed:
            self.failsafe = True
        elif event == RC_FOUND and self.failsafe:
            self.failsafe = False
        elif event == REQUEST_ARM and not self.armed:
            self.refusal = self.arming_refusal()
            if self.refusal is None:
                self.armed = True
        elif event == REQUEST_DISARM:
            self.armed = False

    def _control(self, t_us: int) -> None:
        prev = self._prev_imu_us
        self._ran, self._dt = False, None
        if prev == 0:
            self._prev_imu_us = t_us
            return
        diff = t_us - prev
        self._prev_imu_us = t_us
        if diff < 0:
            self._time_errors = ERROR_TIME_GOING_BACKWARDS
            return
        self._time_errors = 0
        out: tuple[float, ...]
        if HAVE_JIT:  # the compiled kernel directly: the hot path of a simulation
            roll, pitch, p, q, r = self._state
            out = ck.control_cycle(diff, self.armed, roll, pitch, p, q, r, self._ctrl.buf)
        else:  # pragma: no cover - without numba
            out = self._ctrl.run(diff, self.armed, self._state)
        self._dt = out[0]
        self._u = out[1:]
        self._ran = True

    # -- inspection -------------------------------------------------------------------------------
    @property
    def u(self) -> tuple[float, ...]:
        """The last controller output u[0..9]."""
        return self._u

    @property
    def override(self) -> int:
        """The RC override bitfield of the last mux."""
        return self._cm.rc_override

    @property
    def max_thrust(self) -> float:
        """max_thrust (N) the controller scales THROTTLE forces by when USE_MOTOR_PARAM != 0."""
        return self._ctrl.max_thrust

    @property
    def combined(self) -> CommandRecord:
        """The combined command record the controller reads."""
        cm = self._cm
        return CommandRecord(
            tuple(cm.combined.active),
            tuple(cm.combined.types),
            tuple(cm.combined.values),
        )

    @property
    def sticks(self) -> tuple[float, float, float, float]:
        """Sticks (s_X, s_Y, s_Z, s_F): roll, pitch, yaw in about [-1, 1], throttle in [0, 1]."""
        s = self._rc.sticks
        return (s[0], s[1], s[2], s[3])

    @property
    def switches(self) -> tuple[bool, bool, bool, bool]:
        """Switches (ARM, ATT_OVERRIDE, THROTTLE_OVERRIDE, ATT_TYPE)."""
        s = self._rc.switches
        return (s[0], s[1], s[2], s[3])

    def pid_state(self) -> dict[str, tuple[float, float, float]]:
        """Each PID's (integrator, differentiator, prev_x) by name: roll_angle, roll_rate,
        pitch_angle, pitch_rate, yaw_rate."""
        return self._ctrl.pid_state()

    def record(self) -> dict[str, Any]:
        """Everything the reference corpus records after a step (§13 output keys), as JSON-ready
        Python values (non-finite floats as floats)."""
        cm = self._cm
        p = self._params
        return {
            "ran": self._ran,
            "dt": self._dt,
            "u": list(self._u),
            "cmd_active": list(cm.combined.active),
            "cmd_type": list(cm.combined.types),
            "cmd_value": list(cm.combined.values),
            "override": cm.rc_override,
            "offboard_active": any(cm.offboard.active[:6]),
            "sticks": list(self._rc.sticks),
            "switches": list(self._rc.switches),
            "rc_events": list(self._events),
            "errors": self.errors,
            "max_thrust": self._ctrl.max_thrust,
            "eq": [float(p["X_EQ_TORQUE"]), float(p["Y_EQ_TORQUE"]), float(p["Z_EQ_TORQUE"])],
            "pid": {k: list(v) for k, v in self._ctrl.pid_state().items()},
        }

    def __repr__(self) -> str:
        return (
            f"FlightController(armed={self.armed}, failsafe={self.failsafe}, "
            f"errors=0x{self.errors:02x}, loop_order={self.loop_order!r})"
        )


# -- helpers --------------------------------------------------------------------------------------
def _finite(x: object, name: str) -> float:
    try:
        v = float(x)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ControllerInputError(f"{name}: expected a number, got {x!r}") from None
    if not math.isfinite(v):
        raise ControllerInputError(f"{name}: expected a finite number, got {x!r}")
    return v


def _ten(seq: Sequence[Any], name: str) -> Sequence[Any]:
    if len(seq) != N_CHANNELS:
        raise ControllerInputError(f"{name}: expected {N_CHANNELS} values, got {len(seq)}")
    return seq

"""The firmware's command manager (``CommandManager``), ``docs/firmware/controller.md`` §5-§6.

It builds the *combined* command the controller reads from the RC record (sticks), the offboard
record (the companion computer's last OFFBOARD_CONTROL message), the override logic (switches,
stick deviation with its lag, minimum throttle, inactive offboard channels) and the failsafe
template (with the firmware's aliasing quirk, §6.2).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

from flightmix.firmware._controller_kernel import ANGLE, PASSTHROUGH, RATE, THROTTLE
from flightmix.firmware._f32 import round_f32
from flightmix.firmware._rc import (
    STICK_F,
    STICK_X,
    STICK_Y,
    STICK_Z,
    SWITCH_ATT_OVERRIDE,
    SWITCH_ATT_TYPE,
    SWITCH_THR_OVERRIDE,
    RCInput,
)
from flightmix.params import ParamValue

N_CHANNELS = 10
#: Default channel types of every record (§5.1).
DEFAULT_TYPES = (THROTTLE, THROTTLE, THROTTLE, ANGLE, ANGLE, RATE) + (PASSTHROUGH,) * 4
#: Channel types of the offboard record by OFFBOARD_CONTROL mode (§5.3).
OFFBOARD_MODE_TYPES: Mapping[int, tuple[int, ...]] = {
    0: (PASSTHROUGH,) * 10,
    1: (THROTTLE,) * 3 + (RATE, RATE, RATE) + (PASSTHROUGH,) * 4,
    2: (THROTTLE,) * 3 + (ANGLE, ANGLE, RATE) + (PASSTHROUGH,) * 4,
}
#: Parameters whose change rebuilds the failsafe command (§3).
FAILSAFE_PARAMS: frozenset[str] = frozenset(["FIXED_WING", "FAILSAFE_THR"])

# Override bits (§6.4).
OVERRIDE_ATT_SWITCH = 0x001
OVERRIDE_THR_SWITCH = 0x002
OVERRIDE_X = 0x004
OVERRIDE_Y = 0x008
OVERRIDE_Z = 0x010
OVERRIDE_T = 0x020
OVERRIDE_OFFBOARD_X_INACTIVE = 0x040
OVERRIDE_OFFBOARD_Y_INACTIVE = 0x080
OVERRIDE_OFFBOARD_Z_INACTIVE = 0x100
OVERRIDE_OFFBOARD_T_INACTIVE = 0x200
#: Bits that make combined channel c (0..5) come from RC.
CHANNEL_OVERRIDE_MASKS = (0x222, 0x222, 0x222, 0x045, 0x089, 0x111)

#: Error bit raised by an invalid FAILSAFE_THR.
ERROR_INVALID_FAILSAFE = 0x80

_U32 = 0xFFFFFFFF


def f_axis(params: Mapping[str, ParamValue]) -> int:
    """The throttle stick's body axis: RC_F_AXIS if 0, 1 or 2, else 2 (z)."""
    axis = int(params["RC_F_AXIS"])
    return axis if axis in (0, 1, 2) else 2


class Record:
    """A mutable command record: stamp (ms) and 10 channels of (active, type, value)."""

    __slots__ = ("active", "stamp_ms", "types", "values")

    def __init__(self) -> None:
        self.active = [False] * N_CHANNELS
        self.types = list(DEFAULT_TYPES)
        self.values = [0.0] * N_CHANNELS
        self.stamp_ms = 0


class CommandManager:
    """The RC / offboard / failsafe multiplexer.

    Parameters
    ----------
    params
        Current parameter values (full schema dict).
    rc
        The RC input whose sticks and switches the RC record is built from.
    publish
        Called with (types, values) whenever the combined record changes (the controller's
        command input).
    """

    def __init__(
        self,
        params: Mapping[str, ParamValue],
        rc: RCInput,
        publish: Callable[[Sequence[int], Sequence[float]], None],
    ) -> None:
        self.rc = rc
        self.rc_record = Record()
        self.offboard = Record()
        self.combined = Record()
        self._publish = publish
        publish(self.combined.types, self.combined.values)
        # The multirotor template storage is also the active failsafe command (§6.2).
        self.failsafe_command = Record()
        for c in range(6):
            self.failsafe_command.active[c] = True
        self.errors = 0
        self.last_override_ms = [0, 0, 0]
        self.rebuild_failsafe(params)
        self.rc_override = self._determine_override(0, params)

    # -- failsafe ---------------------------------------------------------------------------------
    def rebuild_failsafe(self, params: Mapping[str, ParamValue]) -> None:
        """Rebuild the failsafe command, with the firmware's aliasing (§6.2)."""
        fixed_wing = int(params["FIXED_WING"]) != 0
        thr = float(params["FAILSAFE_THR"])
        if fixed_wing:
            self.errors &= ~ERROR_INVALID_FAILSAFE
        elif thr < 0.0 or thr > 1.0:
            self.errors |= ERROR_INVALID_FAILSAFE
            thr = 0.0
        else:
            self.errors &= ~ERROR_INVALID_FAILSAFE
        fs = self.failsafe_command
        fs.values[f_axis(params)] = thr
        if fixed_wing:
            for c in range(N_CHANNELS):
                fs.active[c] = c < 6
                fs.types[c] = PASSTHROUGH
                fs.values[c] = 0.0

    # -- offboard ---------------------------------------------------------------------------------
    def receive_offboard(
        self, mode: int, u: Sequence[float], valid: Sequence[bool], clock_ms: int
    ) -> bool:
        """Store an OFFBOARD_CONTROL message (values float32); False if its mode is unsupported."""
        types = OFFBOARD_MODE_TYPES.get(mode)
        if types is None:
            return False
        off = self.offboard
        off.types[:] = types
        off.values[:] = u
        off.active[:] = valid
        off.stamp_ms = clock_ms
        return True

    # -- run --------------------------------------------------------------------------------------
    def run(self, clock_ms: int, failsafe: bool, params: Mapping[str, ParamValue]) -> None:
        """``CommandManager::run`` (§6.3)."""
        if failsafe:
            self._set_combined(self.failsafe_command)
            return
        if not self.rc.new_command:
            return
        self.rc.new_command = False
        self._build_rc_record(params)
        off = self.offboard
        if clock_ms > (off.stamp_ms + int(params["OFFBOARD_TIMEOUT"])) & _U32:
            for c in range(N_CHANNELS):
                off.active[c] = False
        self.rc_override = self._determine_override(clock_ms, params)
        self._mux()

    def inject(self, active: Sequence[bool], types: Sequence[int], values: Sequence[float]) -> None:
        """Replace the RC record and the combined record with one command (the harness's
        direct injection)."""
        rec = self.rc_record
        rec.active[:] = active
        rec.types[:] = types
        rec.values[:] = values
        self._set_combined(rec)

    def _set_combined(self, rec: Record) -> None:
        comb = self.combined
        comb.active[:] = rec.active
        comb.types[:] = rec.types
        comb.values[:] = rec.values
        self._publish(comb.types, comb.values)

    def _build_rc_record(self, params: Mapping[str, ParamValue]) -> None:
        rec = self.rc_record
        sticks = self.rc.sticks
        v = rec.values
        t = rec.types
        v[0] = v[1] = v[2] = 0.0
        v[f_axis(params)] = sticks[STICK_F]
        if int(params["FIXED_WING"]) != 0:
            v[3], v[4], v[5] = sticks[STICK_X], sticks[STICK_Y], sticks[STICK_Z]
            for c in range(6):
                t[c] = PASSTHROUGH
            return
        if self.rc.switch_mapped[SWITCH_ATT_TYPE]:
            att = ANGLE if self.rc.switches[SWITCH_ATT_TYPE] else RATE
        else:
            att = RATE if int(params["RC_ATT_MODE"]) == 0 else ANGLE
        if att == RATE:
            sx, sy = float(params["RC_MAX_ROLLRATE"]), float(params["RC_MAX_PITCHRATE"])
        else:
            sx, sy = float(params["RC_MAX_ROLL"]), float(params["RC_MAX_PITCH"])
        v[3] = round_f32(sticks[STICK_X] * sx)
        v[4] = round_f32(sticks[STICK_Y] * sy)
        v[5] = round_f32(sticks[STICK_Z] * float(params["RC_MAX_YAWRATE"]))
        t[3] = t[4] = att
        t[5] = RATE
        t[0] = t[1] = t[2] = THROTTLE

    def _determine_override(self, clock_ms: int, params: Mapping[str, ParamValue]) -> int:
        rc = self.rc
        bits = 0
        if rc.switch_mapped[SWITCH_ATT_OVERRIDE] and rc.switches[SWITCH_ATT_OVERRIDE]:
            bits |= OVERRIDE_ATT_SWITCH
        if rc.switch_mapped[SWITCH_THR_OVERRIDE] and rc.switches[SWITCH_THR_OVERRIDE]:
            bits |= OVERRIDE_THR_SWITCH
        lag = int(params["RC_OVRD_LAG_T"])
        dev = float(params["RC_OVRD_DEV"])
        for k, (stick, bit) in enumerate(
            ((STICK_X, OVERRIDE_X), (STICK_Y, OVERRIDE_Y), (STICK_Z, OVERRIDE_Z))
        ):
            if clock_ms < (self.last_override_ms[k] + lag) & _U32:
                bits |= bit
            elif abs(rc.sticks[stick]) > dev:
                bits |= bit
                self.last_override_ms[k] = clock_ms
        axis = f_axis(params)
        off = self.offboard
        if int(params["TAKE_MIN_THR"]) != 0 and self.rc_record.values[axis] < off.values[axis]:
            bits |= OVERRIDE_T
        if not off.active[3]:
            bits |= OVERRIDE_OFFBOARD_X_INACTIVE
        if not off.active[4]:
            bits |= OVERRIDE_OFFBOARD_Y_INACTIVE
        if not off.active[5]:
            bits |= OVERRIDE_OFFBOARD_Z_INACTIVE
        if not off.active[axis]:
            bits |= OVERRIDE_OFFBOARD_T_INACTIVE
        return bits

    def _mux(self) -> None:
        bits = self.rc_override
        rc = self.rc_record
        off = self.offboard
        comb = self.combined
        ca, ct, cv = comb.active, comb.types, comb.values
        for c in range(N_CHANNELS):
            src = rc if c < 6 and bits & CHANNEL_OVERRIDE_MASKS[c] else off
            ca[c] = src.active[c]
            ct[c] = src.types[c]
            cv[c] = src.values[c]
        self._publish(ct, cv)

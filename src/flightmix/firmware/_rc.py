"""The firmware's RC input handling (``RC``), ``docs/firmware/controller.md`` §4.

One received frame: channel normalisation, the lost-frame check, sticks and switches, and the
stick / switch arming gesture (events only; the state machine acts on them).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from flightmix.firmware._f32 import round_f32
from flightmix.params import ParamValue

#: Receiver channel slots the board has.
N_RC_CHANNELS = 24

#: Parameters whose change remaps the sticks / the switches (reference §3).
STICK_PARAMS: frozenset[str] = frozenset(["RC_X_CHN", "RC_Y_CHN", "RC_Z_CHN", "RC_F_CHN"])
SWITCH_PARAMS: frozenset[str] = frozenset(
    ["RC_ATT_OVRD_CHN", "RC_THR_OVRD_CHN", "RC_ATT_CTRL_CHN", "RC_ARM_CHN"]
    + [f"SWITCH_{k}_DIR" for k in range(5, 9)]
)

#: Stick indices.
STICK_X, STICK_Y, STICK_Z, STICK_F = 0, 1, 2, 3
#: Switch indices, with the parameter that maps each.
SWITCH_ARM, SWITCH_ATT_OVERRIDE, SWITCH_THR_OVERRIDE, SWITCH_ATT_TYPE = 0, 1, 2, 3
_SWITCH_CHANNEL_PARAMS = ("RC_ARM_CHN", "RC_ATT_OVRD_CHN", "RC_THR_OVRD_CHN", "RC_ATT_CTRL_CHN")
_STICK_CHANNEL_PARAMS = ("RC_X_CHN", "RC_Y_CHN", "RC_Z_CHN", "RC_F_CHN")

RC_FOUND = "RC_FOUND"
RC_LOST = "RC_LOST"
REQUEST_ARM = "REQUEST_ARM"
REQUEST_DISARM = "REQUEST_DISARM"

_U32 = 0xFFFFFFFF


_f32 = round_f32


def _int8(x: int) -> int:
    x &= 0xFF
    return x - 0x100 if x >= 0x80 else x


def normalise_pulse(pulse_us: int) -> float:
    """Normalised channel value of a pulse (us): f32((pulse - 1000) / 1000), in double.

    >>> normalise_pulse(1500), normalise_pulse(1800)
    (0.5, 0.800000011920929)
    """
    return _f32((float(pulse_us) - 1000.0) / 1000.0)


class RCInput:
    """RC processing state: channels, sticks, switches, the arming-gesture timer.

    Parameters
    ----------
    params
        Current parameter values (full schema dict).
    """

    def __init__(self, params: Mapping[str, ParamValue]) -> None:
        # 256 slots so that any 8-bit channel number can be read; the firmware reads outside its
        # 24-slot array for numbers >= 24, here those slots are always 0.
        self.channels = [0.0] * 256
        self.sticks = [0.0, 0.0, 0.0, 0.0]  # the reference harness starts them at 0
        self.switches = [False, False, False, False]
        self.new_command = False
        self.arm_acc_ms = 0
        self.arm_prev_ms = 0
        self.stick_channels = (0, 0, 0, 0)
        self.switch_mapped = (False, False, False, False)
        self.switch_channel = (0, 0, 0, 0)
        self.switch_polarity = (1, 1, 1, 1)
        self.remap_sticks(params)
        self.remap_switches(params)

    def remap_sticks(self, params: Mapping[str, ParamValue]) -> None:
        """Stick channels from RC_X/Y/Z/F_CHN (as unsigned 8-bit numbers)."""
        chans = [int(params[name]) & 0xFF for name in _STICK_CHANNEL_PARAMS]
        self.stick_channels = (chans[0], chans[1], chans[2], chans[3])

    def remap_switches(self, params: Mapping[str, ParamValue]) -> None:
        """Switch mapping and polarity (uses RC_NUM_CHN as it is now, §4.3)."""
        num = int(params["RC_NUM_CHN"])
        mapped: list[bool] = []
        chans: list[int] = []
        pols: list[int] = []
        for name in _SWITCH_CHANNEL_PARAMS:
            ch = int(params[name]) & 0xFF
            chans.append(ch)
            mapped.append(3 < ch < num)
            pols.append(_int8(int(params[f"SWITCH_{ch + 1}_DIR"])) if 4 <= ch <= 7 else 1)
        self.switch_mapped = (mapped[0], mapped[1], mapped[2], mapped[3])
        self.switch_channel = (chans[0], chans[1], chans[2], chans[3])
        self.switch_polarity = (pols[0], pols[1], pols[2], pols[3])

    def receive(
        self,
        values: Sequence[float],
        *,
        lost: bool,
        failsafe: bool,
        clock_ms: int,
        armed: bool,
        params: Mapping[str, ParamValue],
    ) -> list[str]:
        """Process one received frame of normalised channel values; returns the RC events.

        ``values`` are the normalised values of channels 0.. (already float32); channels beyond
        them keep their previous value.
        """
        chans = self.channels
        n_given = min(len(values), N_RC_CHANNELS)
        chans[:n_given] = values[:n_given]
        num = min(int(params["RC_NUM_CHN"]), N_RC_CHANNELS)
        if lost or failsafe:
            return [RC_LOST]
        for n in chans[: max(num, 0)]:
            if n < -0.25 or n > 1.25:
                return [RC_LOST]
        events = [RC_FOUND]
        sc = self.stick_channels
        sticks = self.sticks
        sticks[0] = _f32(2.0 * (chans[sc[0]] - 0.5))
        sticks[1] = _f32(2.0 * (chans[sc[1]] - 0.5))
        sticks[2] = _f32(2.0 * (chans[sc[2]] - 0.5))
        sticks[3] = chans[sc[3]]
        mapped, chan, pol, sw = (
            self.switch_mapped,
            self.switch_channel,
            self.switch_polarity,
            self.switches,
        )
        for k in range(4):
            if mapped[k]:
                n = chans[chan[k]]
                sw[k] = n < 0.2 if pol[k] < 0 else n >= 0.8
            else:
                sw[k] = False
        event = self._arming(clock_ms, armed, params)
        if event is not None:
            events.append(event)
        self.new_command = True
        return events

    def _arming(self, clock_ms: int, armed: bool, params: Mapping[str, ParamValue]) -> str | None:
        dt_ms = (clock_ms - self.arm_prev_ms) & _U32
        self.arm_prev_ms = clock_ms
        if self.switch_mapped[SWITCH_ARM]:
            on = self.switches[SWITCH_ARM]
            if on and not armed:
                return REQUEST_ARM
            if not on:
                return REQUEST_DISARM
            return None
        th = float(params["RC_ARM_THRESHOLD"])
        edge = _f32(1.0 - th)
        s_f = self.sticks[STICK_F]
        s_z = self.sticks[STICK_Z]
        if not armed:
            if s_f < th and s_z > edge:
                self.arm_acc_ms = (self.arm_acc_ms + dt_ms) & _U32
            else:
                self.arm_acc_ms = 0
            return REQUEST_ARM if self.arm_acc_ms > 1000 else None
        if s_f < th and s_z < -edge:
            self.arm_acc_ms = (self.arm_acc_ms + dt_ms) & _U32
        else:
            self.arm_acc_ms = 0
        if self.arm_acc_ms > 1000:
            self.arm_acc_ms = 0
            return REQUEST_DISARM
        return None

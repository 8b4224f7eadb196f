"""What the simulator needs from the firmware's RC / command manager / controller path.

:class:`BoardController` is the interface the loop drives, once per board loop iteration, in
the board's order (``docs/firmware/controller.md`` section 2): the controller runs on the combined
command of the previous iteration (the one-iteration command latency), then the received RC
frame and offboard message are processed and the command manager muxes.

:func:`board_controller` returns the implementation over the firmware-equivalent controller.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Protocol

from flightmix.model import DEFAULT_AIR_DENSITY


class BoardController(Protocol):
    """One board's RC input, command manager, controller and arming state."""

    @property
    def errors(self) -> int:
        """Error bits the board holds (0x80 invalid failsafe throttle, ...)."""

    @property
    def max_thrust(self) -> float:
        """The controller's max_thrust (N)."""

    @property
    def armed(self) -> bool:
        """Whether the board is armed (the mixer's armed flag)."""

    def arm(self) -> str | None:
        """Request arming: ``None`` when armed, else why the board refuses (an error set)."""

    def disarm(self) -> None:
        """Disarm."""

    def set_params(self, values: Mapping[str, float]) -> None:
        """Change parameters (the firmware's set path: change callbacks run)."""

    def loop(
        self,
        t_us: int,
        attitude: tuple[float, float, float, float, float],
        rc_us: tuple[int, ...] | None,
        rc_lost: bool,
        offboard: tuple[int, Sequence[float], Sequence[bool]] | None,
    ) -> tuple[Sequence[float], int]:
        """One loop iteration at IMU time ``t_us``: controller on the estimate ``attitude``
        (roll, pitch, p, q, r), then the RC frame ``rc_us`` (None: none received; ``rc_lost``:
        the receiver reports the frame lost), the offboard message ``(mode, u, valid)`` (None:
        none received) and the command manager. Returns the controller output ``u`` (10,) and
        the RC override bitfield the mixer uses."""


class FirmwareBoard:
    """:class:`BoardController` over :class:`flightmix.firmware.FlightController`
    (its loop order ``"firmware"``: one iteration of command latency; its state-machine
    stand-in: an RC frame lost while armed enters failsafe)."""

    def __init__(self, params: Mapping[str, float], rho: float) -> None:
        import flightmix.firmware._flight_controller as fcm

        self._fcm = fcm
        self.fc = fcm.FlightController(dict(params), rho=rho)
        self._rc_key: tuple[int, ...] | None = None
        self._rc_frame: Any = None
        self._lost = fcm.RCFrame(lost=True)

    @property
    def errors(self) -> int:
        return int(self.fc.errors)

    @property
    def max_thrust(self) -> float:
        return float(self.fc.max_thrust)

    @property
    def armed(self) -> bool:
        return bool(self.fc.armed)

    def arm(self) -> str | None:
        reason: str | None = self.fc.arming_refusal()
        if reason is None:
            self.fc.arm()
        return reason

    def disarm(self) -> None:
        self.fc.disarm()

    def set_params(self, values: Mapping[str, float]) -> None:
        self.fc.set_params(values)

    def loop(
        self,
        t_us: int,
        attitude: tuple[float, float, float, float, float],
        rc_us: tuple[int, ...] | None,
        rc_lost: bool,
        offboard: tuple[int, Sequence[float], Sequence[bool]] | None,
    ) -> tuple[Sequence[float], int]:
        frame = None
        if rc_lost:
            frame = self._lost
        elif rc_us is not None:
            if rc_us is not self._rc_key:
                self._rc_key = rc_us
                self._rc_frame = self._fcm.RCFrame(pulses_us=rc_us)
            frame = self._rc_frame
        msg = None
        if offboard is not None:
            msg = self._fcm.OffboardCommand(offboard[0], tuple(offboard[1]), tuple(offboard[2]))
        out = self.fc.step(t_us, state=attitude, rc=frame, offboard=msg)
        return out.u, out.override


def board_controller(
    params: Mapping[str, float], rho: float = DEFAULT_AIR_DENSITY
) -> BoardController:
    """The board's controller path for the parameter values ``params`` (name -> value) and the
    air density ``rho`` (kg/m^3) its sensors report."""
    return FirmwareBoard(params, rho)

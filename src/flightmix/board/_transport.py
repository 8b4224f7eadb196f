"""Byte transports to a board: a serial port (pymavlink's ``mavutil``) or UDP (rosflight_sim's
SIL, section 10).

Both give :meth:`Transport.send` (bytes out) and :meth:`Transport.receive` (bytes in, waiting at
most ``timeout`` seconds; ``b""`` when nothing came). The SIL board sends to the address of the
last datagram it received, so the UDP transport binds an ephemeral port on the same host and the
link sends a HEARTBEAT first.

The serial port is ``mavutil.mavserial`` used as a byte pipe (the link parses with our dialect,
not with mavutil's). UDP is our own socket, because ``mavutil.mavudp`` cannot do what the link
needs: it is IPv4 only, and it swallows every send error, a host name that does not resolve
included, so a typo in ``--udp`` would look like a silent board instead of a one-line error; and
importing ``mavutil`` costs about 0.6 s (it loads the ArduPilot dialect) that UDP would not need.
"""

from __future__ import annotations

import contextlib
import io
import select
import socket
from typing import Any, Protocol

from flightmix.errors import BoardLinkError


class Transport(Protocol):
    """What the link needs from a transport."""

    #: How the port is named in messages (``udp:127.0.0.1:14525``, ``/dev/ttyACM0``).
    name: str

    def send(self, data: bytes) -> None: ...

    def receive(self, timeout: float) -> bytes: ...

    def close(self) -> None: ...


def parse_udp_address(text: str) -> tuple[str, int]:
    """``HOST:PORT`` as a (host, port) pair; :class:`BoardLinkError` if malformed.

    >>> parse_udp_address("127.0.0.1:14525")
    ('127.0.0.1', 14525)
    """
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise BoardLinkError(f"--udp {text!r}: expected HOST:PORT, e.g. 127.0.0.1:14525")
    return host.strip("[]"), int(port)


class UdpTransport:
    """UDP to a board at ``host:port`` (datagrams of whole or partial MAVLink frames)."""

    def __init__(self, host: str, port: int) -> None:
        self.name = f"udp:{host}:{port}"
        try:
            infos = socket.getaddrinfo(host, port, type=socket.SOCK_DGRAM)
        except OSError as exc:
            raise BoardLinkError(f"{self.name}: cannot resolve {host!r}: {exc.strerror}") from None
        family, _, _, _, address = infos[0]
        self._address = address
        self._sock = socket.socket(family, socket.SOCK_DGRAM)
        try:
            self._sock.bind(("::" if family == socket.AF_INET6 else "", 0))
            self._sock.setblocking(False)
        except OSError as exc:
            self._sock.close()
            raise BoardLinkError(f"{self.name}: cannot open a UDP socket: {exc.strerror}") from None

    def send(self, data: bytes) -> None:
        try:
            self._sock.sendto(data, self._address)
        except OSError as exc:
            raise BoardLinkError(f"{self.name}: cannot send: {exc.strerror or exc}") from None

    def receive(self, timeout: float) -> bytes:
        chunks = []
        ready, _, _ = select.select([self._sock], [], [], max(timeout, 0.0))
        while ready:
            try:
                data = self._sock.recv(65536)
            except BlockingIOError:
                break
            except ConnectionRefusedError:  # ICMP port unreachable from a previous send
                continue
            chunks.append(data)
            ready, _, _ = select.select([self._sock], [], [], 0)
        return b"".join(chunks)

    def close(self) -> None:
        self._sock.close()


class SerialTransport:
    """A serial port (USB CDC or a telemetry UART): ``mavutil.mavserial`` over pyserial.

    Raises :class:`BoardLinkError` with the install hint when pymavlink or pyserial is missing.
    """

    #: Most bytes taken from the port in one read.
    READ_SIZE = 65536

    def __init__(self, device: str, baud: int) -> None:
        try:
            import serial
            from pymavlink import mavutil
        except ModuleNotFoundError as exc:
            missing = (exc.name or "pymavlink").split(".")[0]
            raise BoardLinkError(
                f"serial ports need {missing}: pip install 'flightmix[board]'"
            ) from None
        self.name = device
        self._errors = (serial.SerialException, OSError)
        try:
            self._port: Any = mavutil.mavserial(device, baud=baud)
        except (serial.SerialException, ValueError, OSError) as exc:
            raise BoardLinkError(f"{device}: cannot open the serial port: {exc}") from None
        self._port.port.write_timeout = 2.0  # a stalled port fails instead of blocking forever

    def send(self, data: bytes) -> None:
        # mavserial reports a failed write by printing to stdout and returning -1: keep stdout
        # clean (it may be --json output) and say it in one line.
        with contextlib.redirect_stdout(io.StringIO()):
            written = self._port.write(data)
        if written == -1:
            raise BoardLinkError(f"{self.name}: cannot write to the serial port")

    def receive(self, timeout: float) -> bytes:
        try:
            if not self._port.select(max(timeout, 0.0)):
                return b""
            return bytes(self._port.recv(self.READ_SIZE))
        except self._errors as exc:
            raise BoardLinkError(f"{self.name}: cannot read: {exc}") from None

    def close(self) -> None:
        self._port.close()

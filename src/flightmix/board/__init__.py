"""Talk to a ROSflight board over MAVLink: pull, push with read-back, diff.

Messages are packed and parsed by pymavlink's code generated for the firmware's dialect and
shipped in :mod:`flightmix.board._dialect`, so the link over UDP needs no third-party package;
a serial port needs the ``board`` extra (pyserial). Only this package imports them.
:class:`~flightmix.board.BoardLink` is the protocol (docs/firmware/board.md §7) over a
:mod:`~flightmix.board._transport`; :func:`~flightmix.board.push_params` the verified push.
"""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:  # pragma: no cover - at run time see __getattr__
    from flightmix.board._link import BoardLink, LinkTimeouts
    from flightmix.board._push import board_diff, push_params
    from flightmix.board._transport import SerialTransport, UdpTransport, parse_udp_address

#: Where each public name is defined: name -> module (imported on first use).
_EXPORTS: dict[str, str] = {
    "BoardLink": "flightmix.board._link",
    "LinkTimeouts": "flightmix.board._link",
    "SerialTransport": "flightmix.board._transport",
    "UdpTransport": "flightmix.board._transport",
    "board_diff": "flightmix.board._push",
    "parse_udp_address": "flightmix.board._transport",
    "push_params": "flightmix.board._push",
}

__all__ = [
    "BoardLink",
    "LinkTimeouts",
    "SerialTransport",
    "UdpTransport",
    "board_diff",
    "parse_udp_address",
    "push_params",
]


def __getattr__(name: str) -> object:
    """Import a public name on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flightmix.board' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))

"""Talk to a ROSflight board over MAVLink: pull, push with read-back, diff.

Messages are packed and parsed by pymavlink's code generated for the firmware's dialect and
shipped in :mod:`flightmix.board._dialect`, so the link over UDP needs no third-party package;
a serial port needs the ``board`` extra (pyserial). Only this package imports them.
:class:`~flightmix.board.link.BoardLink` is the protocol (docs/firmware/board.md §7) over a
:mod:`~flightmix.board.transport`; :func:`~flightmix.board.push.push_params` the verified push.
"""

"""Talk to a ROSflight board over MAVLink: pull, push with read-back, diff.

Needs the ``board`` extra (pymavlink, pyserial); only this package imports them.
:class:`~flightmix.board.link.BoardLink` is the protocol (docs/firmware/board.md §7) over a
:mod:`~flightmix.board.transport`; :func:`~flightmix.board.push.push_params` the verified push.
"""

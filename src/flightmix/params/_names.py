"""The names and ids of the firmware's mixers, in a module without numpy (the CLI's help uses them).

>>> CANNED_NAMES[CUSTOM_MIXER_ID - 9], FIRMWARE_NAMES[10]
('quad_x', 'INVERTED_VTAIL')
"""

from __future__ import annotations

__all__ = [
    "CANNED_NAMES",
    "CUSTOM_MIXER_ID",
    "FIRMWARE_NAMES",
    "FIXED_WING_IDS",
    "mixer_name_hint",
]

#: Canned mixer names accepted by flightmix (CLI and API), by firmware id.
CANNED_NAMES: tuple[str, ...] = (
    "esc_calibration",
    "quad_plus",
    "quad_x",
    "hex_plus",
    "hex_x",
    "octo_plus",
    "octo_x",
    "y6",
    "x8",
    "fixedwing",
    "vtail",
)
#: The firmware's own names (``mixer.h``), by id.
FIRMWARE_NAMES: tuple[str, ...] = (
    "ESC_CALIBRATION",
    "QUADCOPTER_PLUS",
    "QUADCOPTER_X",
    "HEX_PLUS",
    "HEX_X",
    "OCTO_PLUS",
    "OCTO_X",
    "Y6",
    "X8",
    "FIXEDWING",
    "INVERTED_VTAIL",
)
CUSTOM_MIXER_ID = 11
FIXED_WING_IDS = frozenset({9, 10})


def mixer_name_hint(text: str, *, first: int = 0) -> str:
    """`` (did you mean 'quad_x'?)`` for a mistyped canned mixer name, else ``""``.

    The wording of parameter names' suggestions. ``text`` is compared with flightmix's names
    (case and ``-`` for ``_`` ignored) and with the firmware's (``QUADCOPTR_X`` ->
    ``QUADCOPTER_X``; those first when ``text`` is in upper case). ``first`` leaves out the
    ids below it (1: no ``esc_calibration``). A text with ``.``, ``/`` or ``\\`` is a file name:
    no suggestion.

    >>> mixer_name_hint("quadx"), mixer_name_hint("QUADCOPTR_X"), mixer_name_hint("zzz")
    (" (did you mean 'quad_x'?)", " (did you mean 'QUADCOPTER_X' or 'QUADCOPTER_PLUS'?)", '')
    >>> mixer_name_hint("hexx"), mixer_name_hint("quad_x.yam")
    (" (did you mean 'hex_x'?)", '')
    """
    from flightmix.textio import close_matches

    key = text.strip()
    if any(c in key for c in "./\\"):
        return ""
    low = key.lower().replace("-", "_").replace("+", "_plus")
    ours = close_matches(low, CANNED_NAMES[first:], n=2)
    theirs = close_matches(key.upper(), FIRMWARE_NAMES[first:], n=2)
    # upper case is the firmware's spelling: suggest from its names first
    close = (theirs or ours) if key.isupper() else (ours or theirs)
    if not close:
        return ""
    return f" (did you mean {' or '.join(repr(c) for c in close)}?)"

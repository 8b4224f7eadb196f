"""The firmware's eleven canned mixers, defined once.

Each multirotor table is stored as the firmware stores it: a normalised *effectiveness* table
(rows Fz, Qx, Qy, Qz; columns are outputs), which the firmware pseudo-inverts
(:func:`flightmix.firmware.tables.firmware_pinv`). The two fixed-wing tables are stored already as
mixing matrices (input x output) and applied as they are when they are the primary mixer. The
numbers are the firmware's own (``include/mixer.h``), including its roundings (0.7071, 0.1667,
0.866, 0.3827, 0.9239), so that what flightmix applies is what the board applies.

Motor layouts (top view, nose up; angles from the nose, clockwise positive; spin seen from
above) are in :data:`LAYOUTS`. A CCW rotor has Qz = +1: in NED, +Qz is nose-right, the reaction
torque of a rotor spinning counter-clockwise seen from above.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache

import numpy as np

from flightmix.errors import MixerError
from flightmix.firmware.names import (  # re-exported: the names are defined there
    CANNED_NAMES as CANNED_NAMES,
)
from flightmix.firmware.names import CUSTOM_MIXER_ID as CUSTOM_MIXER_ID
from flightmix.firmware.names import FIRMWARE_NAMES as FIRMWARE_NAMES
from flightmix.firmware.names import FIXED_WING_IDS as FIXED_WING_IDS
from flightmix.firmware.names import mixer_name_hint
from flightmix.firmware.tables import MixerTable, OutputType, firmware_pinv

M, S, A = OutputType.MOTOR, OutputType.SERVO, OutputType.AUX


_R2 = 0.7071  # the firmware's sqrt(2)/2
_S3 = 0.866  # the firmware's sqrt(3)/2
_SIXTH = 0.1667  # the firmware's 1/6
_C8 = 0.9239  # cos(22.5 deg)
_S8 = 0.3827  # sin(22.5 deg)

# Multirotor effectiveness rows (Fz, Qx, Qy, Qz) per output, from mixer.h.
_MULTIROTOR_ROWS: Mapping[int, tuple[Sequence[float], ...]] = {
    0: ([0.1] * 10, [0.0] * 10, [0.0] * 10, [0.0] * 10),
    1: ([-0.25] * 4, [0, -1, 0, 1], [1, 0, -1, 0], [1, -1, 1, -1]),
    2: ([-0.25] * 4, [-_R2, -_R2, _R2, _R2], [_R2, -_R2, -_R2, _R2], [1, -1, 1, -1]),
    3: (
        [-_SIXTH] * 6,
        [0, -_S3, -_S3, 0, _S3, _S3],
        [1, 0.5, -0.5, -1, -0.5, 0.5],
        [1, -1, 1, -1, 1, -1],
    ),
    4: (
        [-_SIXTH] * 6,
        [-0.5, -1, -0.5, 0.5, 1, 0.5],
        [_S3, 0, -_S3, -_S3, 0, _S3],
        [1, -1, 1, -1, 1, -1],
    ),
    5: (
        [-0.125] * 8,
        [0, -_R2, -1, -_R2, 0, _R2, 1, _R2],
        [1, _R2, 0, -_R2, -1, -_R2, 0, _R2],
        [1, -1] * 4,
    ),
    6: (
        [-0.125] * 8,
        [-_S8, -_C8, -_C8, -_S8, _S8, _C8, _C8, _S8],
        [_C8, _S8, -_S8, -_C8, -_C8, -_S8, _S8, _C8],
        [1, -1] * 4,
    ),
    7: (
        [-_SIXTH] * 6,
        [-_S3, -_S3, 0, 0, _S3, _S3],
        [0.5, 0.5, -1, -1, 0.5, 0.5],
        [1, -1] * 3,
    ),
    8: (
        [-0.125] * 8,
        [-_R2] * 4 + [_R2] * 4,
        [_R2, _R2, -_R2, -_R2, -_R2, -_R2, _R2, _R2],
        [1, -1] * 4,
    ),
}

# Fixed-wing mixing entries (input, output, gain): out0 aileron, out1 elevator, out2 rudder,
# out4 throttle.
_FIXED_WING_ENTRIES: Mapping[int, tuple[tuple[int, int, float], ...]] = {
    9: ((0, 4, 1.0), (3, 0, 1.0), (4, 1, 1.0), (5, 2, 1.0)),
    10: ((0, 4, 1.0), (3, 0, 1.0), (4, 1, -0.5), (5, 1, 0.5), (4, 2, 0.5), (5, 2, 0.5)),
}


def _header(mixer_id: int) -> tuple[tuple[OutputType, ...], tuple[float, ...]]:
    if mixer_id == 0:
        return (M,) * 10, (50.0,) * 10
    if mixer_id in (1, 2):
        return (M,) * 4 + (A,) * 6, (490.0,) * 4 + (50.0,) * 6
    if mixer_id in (3, 4, 7):
        return (M,) * 6 + (A,) * 4, (490.0,) * 8 + (50.0,) * 2
    if mixer_id in (5, 6, 8):
        return (M,) * 8 + (A,) * 2, (490.0,) * 8 + (50.0,) * 2
    return (S, S, S, A, M, A, A, A, A, A), (50.0,) * 10


def stored_table(mixer_id: int) -> np.ndarray:
    """The canned table as stored in the firmware, shape (10, 10), float32.

    For ids 0..8 it is the effectiveness table (rows are wrench components, columns outputs);
    for ids 9 and 10 it is the mixing matrix (input x output).
    """
    t = np.zeros((10, 10), dtype=np.float64)
    if mixer_id in _MULTIROTOR_ROWS:
        for row, values in zip((2, 3, 4, 5), _MULTIROTOR_ROWS[mixer_id], strict=True):
            t[row, : len(values)] = values
    else:
        for a, b, gain in _FIXED_WING_ENTRIES[mixer_id]:
            t[a, b] = gain
    return t.astype(np.float32)


@cache
def _canned(mixer_id: int, as_secondary: bool) -> MixerTable:
    types, rates = _header(mixer_id)
    stored = stored_table(mixer_id)
    if mixer_id in FIXED_WING_IDS and not as_secondary:
        matrix, effectiveness = stored, None
    else:
        # The firmware always inverts a canned secondary, fixed-wing tables included.
        matrix, effectiveness = firmware_pinv(stored), stored
    return MixerTable(CANNED_NAMES[mixer_id], mixer_id, types, rates, matrix, effectiveness)


def canned_mixer(name_or_id: str | int, *, as_secondary: bool = False) -> MixerTable:
    """The canned mixer with firmware id or name ``name_or_id``, as the firmware applies it.

    Parameters
    ----------
    name_or_id
        A name of :data:`CANNED_NAMES` (``"quad_x"``), the firmware's name (``"QUADCOPTER_X"``),
        or an id 0..10 (as ``int`` or text).
    as_secondary
        The matrix the firmware applies when this mixer is the *secondary*: identical for ids
        0..8; for 9 and 10 the firmware pseudo-inverts the table (V-tail gains double).

    Examples
    --------
    >>> t = canned_mixer("quad_x")
    >>> t.id, [o.label for o in t.output_types[:5]]
    (2, ['motor', 'motor', 'motor', 'motor', 'aux'])
    >>> float(t.matrix[2, 0])  # Fz -> motor 1
    -1.0
    """
    return _canned(canned_id(name_or_id), as_secondary)


def canned_id(name_or_id: str | int) -> int:
    """The firmware id (0..10) of a canned mixer name or id; :class:`MixerError` if unknown."""
    if isinstance(name_or_id, bool):
        raise MixerError(f"unknown canned mixer {name_or_id!r}")
    if isinstance(name_or_id, int | np.integer):
        if 0 <= int(name_or_id) < len(CANNED_NAMES):
            return int(name_or_id)
        raise MixerError(f"unknown canned mixer id {name_or_id}: canned ids are 0..10")
    key = str(name_or_id).strip()
    if key.isdigit():
        return canned_id(int(key))
    low = key.lower().replace("-", "_").replace("+", "_plus")
    if low in CANNED_NAMES:
        return CANNED_NAMES.index(low)
    if key.upper() in FIRMWARE_NAMES:
        return FIRMWARE_NAMES.index(key.upper())
    raise MixerError(
        f"unknown mixer {name_or_id!r}{mixer_name_hint(key)}: expected one of "
        f"{', '.join(CANNED_NAMES)} or an id 0..10"
    )


@dataclass(frozen=True)
class RotorLayout:
    """Where a canned mixer's rotor sits: angle from the nose (deg, clockwise), spin, coaxial."""

    output: int
    angle_deg: float
    spin: str  # "CCW" or "CW", seen from above
    coaxial_upper: bool | None = None


def _ring(n: int, start: float, coaxial: bool = False) -> tuple[RotorLayout, ...]:
    out = []
    for i in range(n):
        if coaxial:
            angle = start + (i // 2) * (720.0 / n)
            out.append(RotorLayout(i, angle % 360, "CCW" if i % 2 == 0 else "CW", i % 2 == 0))
        else:
            out.append(RotorLayout(i, (start + i * 360.0 / n) % 360, "CCW" if i % 2 == 0 else "CW"))
    return tuple(out)


#: Motor layouts of the canned multirotor mixers (reference section 9), by id.
LAYOUTS: Mapping[int, tuple[RotorLayout, ...]] = {
    1: _ring(4, 0.0),
    2: _ring(4, 45.0),
    3: _ring(6, 0.0),
    4: _ring(6, 30.0),
    5: _ring(8, 0.0),
    6: _ring(8, 22.5),
    7: _ring(6, 60.0, coaxial=True),
    8: _ring(8, 45.0, coaxial=True),
}

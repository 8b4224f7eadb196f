"""The firmware's eleven canned mixers, defined once.

Each multirotor table is stored as the firmware stores it: a normalised *effectiveness* table
(rows Fz, Qx, Qy, Qz; columns are outputs), which the firmware pseudo-inverts at every boot with
its own float32 SVD; :func:`flightmix.firmware.invert_mixer` repeats that computation
operation for operation, so the applied matrices equal the firmware's in every bit (x86-64
build). The two fixed-wing tables are stored already as mixing matrices (input x output) and
applied as they are when they are the primary mixer. The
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
from numpy.typing import NDArray

from flightmix.errors import MixerError
from flightmix.firmware._inversion import invert_mixer
from flightmix.firmware._tables import MixerTable, OutputType
from flightmix.params import (
    CANNED_NAMES as CANNED_NAMES,  # re-exported: the names are defined there
)
from flightmix.params import CUSTOM_MIXER_ID as CUSTOM_MIXER_ID
from flightmix.params import FIRMWARE_NAMES as FIRMWARE_NAMES
from flightmix.params import FIXED_WING_IDS as FIXED_WING_IDS
from flightmix.params import mixer_name_hint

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
def _inverted(mixer_id: int) -> NDArray[np.float32]:
    """``Mixer::invert_mixer`` of the canned table ``mixer_id`` (computed once, on first use)."""
    return invert_mixer(stored_table(mixer_id))


@cache
def _canned(mixer_id: int, as_secondary: bool) -> MixerTable:
    types, rates = _header(mixer_id)
    stored = stored_table(mixer_id)
    if mixer_id in FIXED_WING_IDS and not as_secondary:
        matrix, effectiveness = stored, None
    else:
        # The firmware always inverts a canned secondary, fixed-wing tables included.
        matrix, effectiveness = _inverted(mixer_id), stored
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

    Notes
    -----
    The matrix of ids 0..8 (and of every id with ``as_secondary``) is the firmware's own float32
    pseudo-inverse, equal in every bit to what ``Mixer::invert_mixer`` computes on x86-64
    (:func:`flightmix.firmware.invert_mixer`); see :func:`firmware_derived_matrix`
    for which parameters the firmware rewrites from it at boot.

    Examples
    --------
    >>> t = canned_mixer("quad_x")
    >>> t.id, [o.label for o in t.output_types[:5]]
    (2, ['motor', 'motor', 'motor', 'motor', 'aux'])
    >>> round(float(t.matrix[2, 0]), 6)  # Fz -> motor 1
    -1.0
    >>> float(t.matrix[2, 1])  # the firmware's float32 SVD: not exactly -1
    -0.9999997615814209
    """
    return _canned(canned_id(name_or_id), as_secondary)


def firmware_derived_matrix(
    name_or_id: str | int, *, as_secondary: bool = False
) -> NDArray[np.float32]:
    """The matrix the firmware derives at boot for canned mixer ``name_or_id`` (read-only).

    ``Mixer::init_mixing`` (rosflight_firmware ``src/mixer.cpp``) runs at boot and again whenever
    ``PRIMARY_MIXER``, ``SECONDARY_MIXER``, ``USE_MOTOR_PARAM`` or ``RC_F_AXIS`` changes. It
    rewrites these parameters, whatever the board held before:

    * ``PRIMARY_MIXER`` canned (0..10): every ``PRI_MIXER_<i>_<j>``, and the header
      ``PRI_MIXER_OUT_<i>`` / ``PRI_MIXER_PWM_<i>``. For 0..8 the matrix is the float32
      pseudo-inverse of the canned table; for 9 and 10 it is the table itself.
    * ``SECONDARY_MIXER`` canned (0..10): every ``SEC_MIXER_<i>_<j>``, always the pseudo-inverse
      of the table, the fixed-wing ones included (the firmware's test
      ``mixer_choice != FIXEDWING || mixer_choice != INVERTED_VTAIL`` is always true); call with
      ``as_secondary=True``.
    * ``SECONDARY_MIXER`` invalid (12 and above): every ``SEC_MIXER_<i>_<j>`` becomes a copy of the
      primary matrix (for a canned primary, this function's result for the primary id).
    * ``PRIMARY_MIXER`` or ``SECONDARY_MIXER`` 11 (custom): nothing is derived; the matrix is read
      from the parameters. An invalid ``PRIMARY_MIXER`` is an error and writes nothing.

    The result equals, bit for bit, what the x86-64 build of the firmware computes; a target
    whose float arithmetic differs (the STM32H7 build fuses multiply-adds) may differ in the last
    bits (within 1e-6).

    Parameters
    ----------
    name_or_id
        A canned mixer name or id 0..10 (see :func:`canned_mixer`).
    as_secondary
        The matrix for ``SECONDARY_MIXER`` rather than ``PRIMARY_MIXER``.

    Returns
    -------
    numpy.ndarray
        Shape (10, 10), float32, input x output (entry ``[a, b]``: input ``a`` to output ``b``).

    Examples
    --------
    >>> m = firmware_derived_matrix("quad_x")
    >>> m.dtype, m.shape, float(m[2, 0])
    (dtype('float32'), (10, 10), -1.0000001192092896)
    """
    return canned_mixer(name_or_id, as_secondary=as_secondary).matrix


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

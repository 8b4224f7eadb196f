"""Mixer tables: a header (output types, PWM rates) and a 10x10 matrix laid out input x output.

Conventions (the firmware's): inputs are ``Fx, Fy, Fz, Qx, Qy, Qz, u6, u7, u8, u9`` in the body
frame NED (forces in throttle units or newtons, torques in throttle units or newton-metres); the
matrix entry ``matrix[a, b]`` is parameter ``PRI_MIXER_a_b``: input ``a`` (row) to output ``b``
(column). Output ``b`` of the mixer is ``sum_a u[a] * matrix[a, b]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import MixerError
from flightmix.model import INPUT_LABELS as INPUT_LABELS
from flightmix.params import N_INPUTS, N_MIXER_OUTPUTS

#: Singular values below this fraction of the largest count as zero in the firmware's inverse.
PINV_RELATIVE_THRESHOLD = 10 * float(np.finfo(np.float32).eps)
#: Entries of an inverted canned table smaller than this are set to zero by the firmware.
PINV_ZERO_BELOW = 1e-6


class OutputType(IntEnum):
    """Type of a mixer output, as stored in ``PRI_MIXER_OUT_i``."""

    AUX = 0
    SERVO = 1
    MOTOR = 2
    GPIO = 3

    @property
    def label(self) -> str:
        """Lower-case name used in text and JSON: ``aux``, ``servo``, ``motor`` or ``gpio``."""
        return self.name.lower()

    @property
    def short(self) -> str:
        """The firmware's one-letter (or AUX) name: ``AUX``, ``S``, ``M``, ``G``."""
        return ("AUX", "S", "M", "G")[self.value]

    @classmethod
    def parse(cls, text: str) -> OutputType:
        """Parse ``aux``/``servo``/``motor``/``gpio`` or the firmware's ``AUX``/``S``/``M``/``G``.

        >>> OutputType.parse("S"), OutputType.parse("motor")
        (<OutputType.SERVO: 1>, <OutputType.MOTOR: 2>)
        """
        key = text.strip().lower()
        for t in cls:
            if key in (t.label, t.short.lower()):
                return t
        raise MixerError(f"expected aux, servo, motor or gpio, got {text!r}")


def _readonly(a: NDArray[np.float32]) -> NDArray[np.float32]:
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class MixerTable:
    """A mixer as the firmware holds it: header plus matrix.

    Attributes
    ----------
    name
        ``quad_x`` and so on for canned mixers, ``custom`` for one loaded from parameters.
    id
        The firmware mixer id (0..10 canned, 11 custom).
    output_types
        Type of each of the 10 mixer outputs.
    pwm_rate_hz
        PWM rate of each of the 10 outputs, in Hz.
    matrix
        The applied mixing matrix, shape (10, 10), float32, input x output (read-only).
    effectiveness
        For canned multirotor tables: the normalised effectiveness table the firmware inverts,
        shape (10, 10), rows are wrench components and inputs, columns outputs; ``None`` otherwise.
    """

    name: str
    id: int
    output_types: tuple[OutputType, ...]
    pwm_rate_hz: tuple[float, ...]
    matrix: NDArray[np.float32]
    effectiveness: NDArray[np.float32] | None = None

    def __post_init__(self) -> None:
        if len(self.output_types) != N_MIXER_OUTPUTS or len(self.pwm_rate_hz) != N_MIXER_OUTPUTS:
            raise MixerError("a mixer header has 10 output types and 10 PWM rates")
        m = np.array(self.matrix, dtype=np.float32)
        if m.shape != (N_INPUTS, N_MIXER_OUTPUTS):
            raise MixerError(f"a mixer matrix has shape (10, 10), got {m.shape}")
        object.__setattr__(self, "matrix", _readonly(m))
        if self.effectiveness is not None:
            e = np.array(self.effectiveness, dtype=np.float32)
            object.__setattr__(self, "effectiveness", _readonly(e))

    def to_json(self) -> dict[str, Any]:
        """The stable JSON form of the table (``flightmix show --json``): name, id, header
        (output type labels, PWM rates in Hz), the applied matrix (10 x 10, input x output) and
        the effectiveness table or ``None``.

        >>> from flightmix.firmware._canned import canned_mixer
        >>> data = canned_mixer("quad_x").to_json()
        >>> data["name"], data["output_types"][:5], [round(x, 6) for x in data["matrix"][2][:4]]
        ('quad_x', ['motor', 'motor', 'motor', 'motor', 'aux'], [-1.0, -1.0, -1.0, -1.0])
        """
        return {
            "name": self.name,
            "id": self.id,
            "output_types": [t.label for t in self.output_types],
            "pwm_rate_hz": [float(r) for r in self.pwm_rate_hz],
            "matrix": [[float(x) for x in row] for row in self.matrix],
            "effectiveness": None
            if self.effectiveness is None
            else [[float(x) for x in row] for row in self.effectiveness],
        }

    def column_labels(self) -> list[str]:
        """``out0:motor`` ... labels of the 10 output columns."""
        return [f"out{i}:{t.label}" for i, t in enumerate(self.output_types)]

    def __repr__(self) -> str:
        return f"<MixerTable {self.name} (id {self.id})>\n" + format_matrix(
            self.matrix, INPUT_LABELS, self.column_labels()
        )


def format_matrix(
    matrix: NDArray[np.floating] | Sequence[Sequence[float]],
    row_labels: Sequence[str],
    col_labels: Sequence[str],
    *,
    digits: int = 6,
    header_rows: Sequence[tuple[str, Sequence[str]]] = (),
) -> str:
    """A plain-text table of ``matrix`` with labelled rows and columns (zeros shown as ``0``).

    ``header_rows`` are (label, cells) rows printed above the matrix in the same columns, for
    the output types and PWM rates of a mixer.
    """
    m = np.asarray(matrix, dtype=np.float64)
    body = [
        (label, [_fmt(x, digits) for x in row]) for label, row in zip(row_labels, m, strict=True)
    ]
    return format_table(col_labels, [*header_rows, *body])


def format_table(col_labels: Sequence[str], rows: Sequence[tuple[str, Sequence[str]]]) -> str:
    """Right-aligned columns under ``col_labels``, each row led by its label."""
    width = max([len(c) for c in col_labels] + [len(c) for _, cells in rows for c in cells] + [1])
    lw = max([len(label) for label, _ in rows] + [0])
    lines = [" " * lw + "  " + " ".join(c.rjust(width) for c in col_labels)]
    for label, cells in rows:
        lines.append(label.ljust(lw) + "  " + " ".join(c.rjust(width) for c in cells))
    return "\n".join(lines)


def _fmt(x: float, digits: int) -> str:
    if x == 0:
        return "0"
    return f"{x:.{digits}g}"


def firmware_pinv(table: NDArray[np.floating]) -> NDArray[np.float32]:
    """A float64 approximation of the matrix the firmware applies for a canned table.

    ``pinv(table)^T`` with singular values below ``10 * FLT_EPSILON * sigma_max`` counted as zero
    and every entry with ``|x| < 1e-6`` set to zero, computed in float64 and rounded: it agrees
    with the firmware within 2e-6 but not in every bit (171 of the 1,100 entries of the canned
    primaries differ in their last bits). For the firmware's own float32 result, bit for bit, use
    :func:`flightmix.firmware.invert_mixer` (what the canned mixers use).

    Parameters
    ----------
    table
        Effectiveness table, shape (10, 10): rows wrench components, columns outputs.

    Returns
    -------
    numpy.ndarray
        Applied matrix, shape (10, 10), float32, input x output.
    """
    t = np.asarray(table, dtype=np.float64)
    u, s, vt = np.linalg.svd(t)
    if s.size == 0 or s[0] == 0.0:
        return np.zeros((N_INPUTS, N_MIXER_OUTPUTS), dtype=np.float32)
    keep = s > PINV_RELATIVE_THRESHOLD * s[0]
    s_inv = np.where(keep, 1.0 / np.where(keep, s, 1.0), 0.0)
    pinv = (vt.T * s_inv) @ u.T  # (outputs x inputs)
    applied: NDArray[np.float64] = pinv.T
    applied[np.abs(applied) < PINV_ZERO_BELOW] = 0.0
    return applied.astype(np.float32)

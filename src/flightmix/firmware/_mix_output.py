"""What the firmware mixer returns: :class:`MixOutput` for one command, :class:`BatchOutput` for
many, and the check of the arrays a caller gives a batch to write into.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import MixerError
from flightmix.params import N_OUTPUTS

__all__ = ["BatchOutput", "MixOutput", "out_arrays"]


@dataclass(frozen=True, eq=False)
class MixOutput:
    """What the board outputs for one command.

    Attributes
    ----------
    raw : numpy.ndarray, float32 (14,)
        Raw output per channel: motors in [0, 1], servos mapped to [0, 1] (0.5 is centre).
    pwm_us : numpy.ndarray, int32 (14,)
        STM32 pulse width per channel, microseconds (1000..2000), truncated as the firmware does.
    types : tuple of str (14,)
        What drives each channel: ``motor``, ``servo``, ``aux`` (nothing written) or ``gpio``.
    max_output : float
        The firmware's saturation divisor (largest |motor output| before scaling, at least 1).
    warnings, errors : tuple of str
        What the firmware would log.
    """

    raw: NDArray[np.float32]
    pwm_us: NDArray[np.int32]
    types: tuple[str, ...]
    max_output: float
    warnings: tuple[str, ...]
    errors: tuple[str, ...]

    def to_json(self) -> dict[str, Any]:
        """The stable JSON form of one mix (``flightmix mix --json``): per channel its type, raw
        output (``null`` where it is not finite) and pulse width in microseconds.

        >>> from flightmix.firmware._mixer import Mixer
        >>> out = Mixer({"PRIMARY_MIXER": 2}).mix([0, 0, -0.5, 0, 0, 0])
        >>> out.to_json()["outputs"][0]
        {'channel': 0, 'type': 'motor', 'raw': 0.5000000596046448, 'pwm_us': 1500}
        """
        return {
            "outputs": [
                {"channel": i, "type": t, "raw": _json_float(r), "pwm_us": int(p)}
                for i, (t, r, p) in enumerate(zip(self.types, self.raw, self.pwm_us, strict=True))
            ],
            "warnings": list(self.warnings),
            "errors": list(self.errors),
        }


def _json_float(x: object) -> float | None:
    """A float for JSON, or None (``null``) for NaN and infinities (not valid JSON)."""
    v = float(x)  # type: ignore[arg-type]
    return v if math.isfinite(v) else None


@dataclass(frozen=True, eq=False)
class BatchOutput:
    """What the board outputs for N commands: ``raw`` (N, 14) float32, ``pwm_us`` (N, 14) int32,
    ``max_output`` (N,) float32, channel ``types`` (14,), and the warnings and errors of all rows
    (each message once, with how many rows it concerns)."""

    raw: NDArray[np.float32]
    pwm_us: NDArray[np.int32]
    types: tuple[str, ...]
    max_output: NDArray[np.float32]
    warnings: tuple[str, ...]
    errors: tuple[str, ...]


def out_arrays(
    out: object, n: int
) -> tuple[NDArray[np.float32], NDArray[np.int32], NDArray[np.float32]]:
    """The caller's output arrays for ``mix_batch(..., out=...)``, checked."""
    arrays: Any = (out.raw, out.pwm_us, out.max_output) if isinstance(out, BatchOutput) else out
    try:
        raw, pwm, peak = arrays
    except (TypeError, ValueError):
        raise MixerError("out: expected a BatchOutput or (raw, pwm_us, max_output)") from None
    for name, a, dtype, shape in (
        ("raw", raw, np.float32, (n, N_OUTPUTS)),
        ("pwm_us", pwm, np.int32, (n, N_OUTPUTS)),
        ("max_output", peak, np.float32, (n,)),
    ):
        if not isinstance(a, np.ndarray) or a.dtype != dtype or a.shape != shape:
            raise MixerError(
                f"out: {name}: expected a {np.dtype(dtype).name} array of shape {shape}, got "
                f"{getattr(a, 'dtype', type(a).__name__)} {getattr(a, 'shape', '')}"
            )
        if not (a.flags.c_contiguous or a.flags.f_contiguous) or not a.flags.writeable:
            raise MixerError(f"out: {name}: expected a writable contiguous array")
    if raw.flags.c_contiguous != pwm.flags.c_contiguous:
        raise MixerError("out: raw and pwm_us: expected the same memory order (both C or both F)")
    return raw, pwm, peak

"""The rotors a mixing matrix implies: positions, thrust axes and spins read back from the
matrix (:func:`infer_rotors`), and the spin pattern they should follow (:func:`spin_breaks`).

``flightmix plot`` draws a custom mixer from this inferred layout; ``flightmix check`` compares a
custom mixer checked without an airframe with it (a rotor spinning like its neighbours).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from flightmix.firmware import MixerTable, OutputType
from flightmix.model import actuator_columns
from flightmix.model import table_effectiveness as mixer_effectiveness

__all__ = [
    "InferredRotor",
    "Spin",
    "SpinBreak",
    "Vector",
    "column_rotors",
    "infer_rotors",
    "spin_breaks",
]

Spin = Literal["CCW", "CW"]
Vector = tuple[float, float, float]


@dataclass(frozen=True)
class InferredRotor:
    """A rotor as a mixing matrix implies it.

    ``position`` is the part of the rotor's position perpendicular to its thrust, in the units of
    the matrix (arbitrary for a normalised mixer); ``axis`` the unit thrust direction; ``spin``
    from the drag torque along the axis (``None`` when there is none, or no thrust).
    """

    output: int
    position: Vector
    axis: Vector
    spin: Spin | None
    thrust: float


def infer_rotors(table: MixerTable) -> list[InferredRotor]:
    """Rotor positions, axes and spins implied by a mixing matrix (see :func:`table_layout`).

    The effectiveness of output i is column i of ``E = pinv(matrix[:6, actuators].T)``:
    force ``F`` and torque ``Q``. The thrust axis is ``F / |F|``; the torque splits into the
    moment of the thrust, ``r x F`` (perpendicular to F), and the drag torque along the axis,
    ``-s kQ e`` with ``s = +1`` for CCW seen from above; so ``r = F x Q / |F|^2`` and
    ``s = -sign(Q . e)``. For an upright rotor this is ``x = Qy / T``, ``y = -Qx / T`` and CCW
    when ``Qz > 0``.

    >>> from flightmix.firmware import canned_mixer
    >>> [(r.output, r.spin, round(r.position[0], 2), round(r.position[1], 2))
    ...  for r in infer_rotors(canned_mixer("quad_x"))][:2]
    [(0, 'CCW', 2.83, 2.83), (1, 'CW', -2.83, 2.83)]
    """
    cols = actuator_columns(table)
    e = mixer_effectiveness(table, cols)
    out: list[InferredRotor] = []
    thrusts = [float(np.linalg.norm(e[:3, k])) for k in range(len(cols))]
    scale = max(thrusts, default=0.0)
    for k, col in enumerate(cols):
        if table.output_types[col] != OutputType.MOTOR:
            continue
        f = e[:3, k]
        q = e[3:6, k]
        t = thrusts[k]
        if scale == 0.0 or t < 1e-6 * scale:
            out.append(InferredRotor(col, (0.0, 0.0, 0.0), (0.0, 0.0, -1.0), None, 0.0))
            continue
        axis = f / t
        r = np.cross(f, q) / t**2
        drag = float(q @ axis)
        spin: Spin | None = None
        if abs(drag) > 1e-6 * max(float(np.linalg.norm(q)), 1e-300):
            spin = "CCW" if drag < 0 else "CW"
        out.append(
            InferredRotor(
                col,
                (float(r[0]), float(r[1]), float(r[2])),
                (float(axis[0]), float(axis[1]), float(axis[2])),
                spin,
                t,
            )
        )
    return out


def column_rotors(table: MixerTable) -> list[InferredRotor]:
    """The motors of a multirotor mixer as its own columns show them, without inverting it.

    For upright rotors a mixer's roll and pitch gains have the signs of the rotor's position
    (``Qy`` gain with x, ``-Qx`` gain with y) and its yaw gain the sign of its spin (``Qz > 0``:
    CCW). The rows may be scaled differently (a normalised design), which distorts angles but
    keeps the order of the rotors around the hub, so :func:`spin_breaks` can judge the result.
    Unlike :func:`infer_rotors` a wrong gain of one column stays in that column. ``position`` is
    in the matrix's units; ``axis`` is up (0, 0, -1) for a column that lifts (Fz gain < 0), else
    the spin is unknown (``None``).

    >>> from flightmix.firmware import canned_mixer
    >>> [(r.output, r.spin) for r in column_rotors(canned_mixer("quad_x"))][:2]
    [(0, 'CCW'), (1, 'CW')]
    """
    m = np.asarray(table.matrix, dtype=np.float64)
    out: list[InferredRotor] = []
    for col, kind in enumerate(table.output_types):
        if kind != OutputType.MOTOR:
            continue
        qx, qy, qz, fz = float(m[3, col]), float(m[4, col]), float(m[5, col]), float(m[2, col])
        lifts = fz < 0.0
        spin: Spin | None = None
        if lifts and qz != 0.0:
            spin = "CCW" if qz > 0 else "CW"
        axis = (0.0, 0.0, -1.0) if lifts else (0.0, 0.0, 1.0)
        out.append(InferredRotor(col, (qy, -qx, 0.0), axis, spin, abs(fz)))
    return out


@dataclass(frozen=True)
class SpinBreak:
    """A rotor whose spin breaks the pattern of the layout a mixer implies.

    ``output`` spins ``spin`` like ``neighbours`` (the outputs next to it around the hub, or
    the other rotor of its coaxial pair), where the pattern wants the other spin.
    """

    output: int
    spin: Spin
    neighbours: tuple[int, ...]
    coaxial: bool


#: Rotors closer than this fraction of the largest hub distance share a position (coaxial).
_SAME_PLACE = 0.05
#: Thrust axes within this angle of vertical count as upright (a tilted hex is a few degrees).
_UPRIGHT_DEG = 30.0


def spin_breaks(rotors: list[InferredRotor]) -> list[SpinBreak] | None:
    """Where the spins of ``rotors`` break the usual pattern of a flat multirotor.

    The pattern: the rotors of a coaxial pair spin opposite ways; around the hub, single rotors
    alternate (an even number of them). Returns the rotors whose spin alone breaks it (one per
    coaxial pair of the same spin; one rotor whose flip makes the ring alternate), ``[]`` when
    the pattern holds, or ``None`` when the layout has no such pattern to judge (fewer than 4
    rotors, tilted rotors, a spin the matrix does not show, an odd ring, or a ring that one flip
    does not mend).

    >>> from flightmix.firmware import canned_mixer
    >>> spin_breaks(column_rotors(canned_mixer("quad_x")))
    []
    """
    if len(rotors) < 4 or any(r.spin is None for r in rotors):
        return None
    if any(-r.axis[2] < math.cos(math.radians(_UPRIGHT_DEG)) for r in rotors):
        return None
    reach = max(math.hypot(r.position[0], r.position[1]) for r in rotors)
    if reach <= 0.0:
        return None
    places: list[list[InferredRotor]] = []
    for r in rotors:
        for group in places:
            p = group[0].position
            if math.hypot(r.position[0] - p[0], r.position[1] - p[1]) < _SAME_PLACE * reach:
                group.append(r)
                break
        else:
            places.append([r])
    if any(len(g) > 2 for g in places):
        return None
    pairs = [g for g in places if len(g) == 2]
    singles = [g[0] for g in places if len(g) == 1]
    if pairs and singles:
        return None
    if pairs:
        return [
            SpinBreak(g[1].output, g[1].spin, (g[0].output,), True)  # type: ignore[arg-type]
            for g in pairs
            if g[0].spin == g[1].spin
        ]
    ring = sorted(singles, key=lambda r: math.atan2(r.position[1], r.position[0]))
    n = len(ring)
    if n % 2:
        return None

    def alternates(spins: list[Spin | None]) -> bool:
        return all(spins[k] != spins[(k + 1) % n] for k in range(n))

    spins = [r.spin for r in ring]
    if alternates(spins):
        return []
    found = []
    for k in range(n):
        flipped = list(spins)
        flipped[k] = "CW" if spins[k] == "CCW" else "CCW"
        if alternates(flipped):
            near = (ring[(k - 1) % n].output, ring[(k + 1) % n].output)
            found.append(SpinBreak(ring[k].output, spins[k], near, False))  # type: ignore[arg-type]
    return found if len(found) == 1 else None

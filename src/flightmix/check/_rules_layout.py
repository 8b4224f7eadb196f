"""``layout-pattern``: a custom multirotor mixer checked without an airframe (issue 13, item 3).

Without ``--airframe`` the wiring cannot be checked against the real geometry, but the signs of a
mixer's motor columns (Fz, Qx, Qy, Qz rows) still show a pattern: the canned layouts' columns on
the same motor outputs. A mixer that matches one of them except for one swapped pair of columns,
or one column whose yaw gain has the other sign (a rotor spinning the other way), is reported;
otherwise the layout the mixer's own columns imply (positions from the roll and pitch gains,
spins from the yaw gains, in any numbering: :func:`flightmix.analysis.column_rotors`) is
checked for a rotor that spins like its neighbours, or like the other rotor of its coaxial pair.
Any other custom multirotor gets an info line that ``--airframe`` would check the wiring.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from numpy.typing import NDArray

from flightmix.analysis import column_rotors, spin_breaks
from flightmix.check._context import Context
from flightmix.check._findings import Finding, make
from flightmix.firmware import CANNED_NAMES, LAYOUTS, OutputType, canned_mixer
from flightmix.params import mixer_param

#: Rows compared: Fz, Qx, Qy, Qz.
_ROWS = (2, 3, 4, 5)
#: Entries below this fraction of their row's largest are taken as zero.
_ZERO = 0.05


def sign_pattern(columns: NDArray[np.float64]) -> NDArray[np.int64]:
    """Signs (-1, 0, 1) of ``columns`` (rows x motors), entries below 5 % of their row's largest
    magnitude taken as 0.

    >>> sign_pattern(np.array([[1.0, -0.01, -2.0]])).tolist()
    [[1, 0, -1]]
    """
    top = np.abs(columns).max(axis=1, keepdims=True)
    small = np.abs(columns) <= _ZERO * np.where(top > 0, top, 1.0)
    return np.where(small, 0, np.sign(columns)).astype(np.int64)


def breaks(
    mixer: NDArray[np.float64], canned: NDArray[np.float64]
) -> tuple[str, tuple[int, ...]] | None:
    """How the sign pattern of ``mixer``'s motor columns (rows Fz, Qx, Qy, Qz x motors) breaks
    ``canned``'s: ``("same", ())``, ``("swap", (i, j))`` (columns i and j exchanged),
    ``("spin", (i,))`` (column i's yaw sign flipped), or None (not one change away)."""
    s, c = sign_pattern(mixer), sign_pattern(canned)
    if np.array_equal(s, c):
        return "same", ()
    n = s.shape[1]
    for i in range(n):
        for j in range(i + 1, n):
            t = c.copy()
            t[:, [i, j]] = t[:, [j, i]]
            if np.array_equal(s, t):
                return "swap", (i, j)
    for i in range(n):
        t = c.copy()
        t[3, i] = -t[3, i]
        if np.array_equal(s, t):
            return "spin", (i,)
    return None


def layout_pattern(ctx: Context) -> Iterator[Finding]:
    """``layout-pattern``: without an airframe, a custom multirotor's motor columns compared with
    the canned layouts on the same outputs."""
    if ctx.airframe is not None or ctx.mixer is None or not ctx.primary_is_custom:
        return
    motors = ctx.motors
    if len(motors) < 3 or ctx.kind != "multirotor":
        return
    mixer = ctx.primary[list(_ROWS)][:, motors]
    if not np.all(np.isfinite(mixer)):
        return
    found = _canned_break(ctx, mixer, motors)
    if found is None:
        found = _implied_spin_break(ctx)
    if found is not None:
        yield found
        return
    yield make(
        "layout-unchecked",
        f"a custom multirotor mixer on motor outputs {', '.join(map(str, motors))}: no column "
        "breaks the pattern of a canned layout or of the layout the mixer implies, but the wiring "
        "is only checked against an airframe",
        "pass --airframe AIRFRAME (the file it was designed from, or a canned layout name) to "
        "check which motor is on which output and which way it spins",
        [],
        lines=ctx.lines,
    )


def _canned_break(ctx: Context, mixer: NDArray[np.float64], motors: list[int]) -> Finding | None:
    """The first canned layout on the same motor outputs whose pattern ``mixer`` (rows Fz, Qx,
    Qy, Qz x motors) breaks by one swapped pair or one yaw sign, as a finding."""
    for mixer_id in LAYOUTS:
        table = canned_mixer(mixer_id)
        canned_motors = [i for i, t in enumerate(table.output_types) if t == OutputType.MOTOR]
        if canned_motors != motors:
            continue
        name = CANNED_NAMES[mixer_id]
        found = breaks(mixer, np.asarray(table.matrix, dtype=np.float64)[list(_ROWS)][:, motors])
        if found is None or found[0] == "same":
            continue
        kind, cols = found
        outs = [motors[k] for k in cols]
        names = [mixer_param("PRI", a, b) for b in outs for a in _ROWS]
        if kind == "swap":
            return make(
                "layout-pattern",
                f"the motor columns follow the {name} pattern except outputs {outs[0]} and "
                f"{outs[1]}, which are exchanged: two motors swapped in the mixer or the wiring?",
                f"if the vehicle is laid out as {name}, exchange the PRI_MIXER columns of "
                f"outputs {outs[0]} and {outs[1]}; pass --airframe to check against the real "
                "geometry",
                names,
                lines=ctx.lines,
            )
        return make(
            "layout-pattern",
            f"the motor columns follow the {name} pattern except output {outs[0]}, whose "
            "yaw gain has the other sign: a rotor spinning the other way than its "
            "neighbours?",
            f"check the spin of the motor on output {outs[0]} (and its propeller); pass "
            "--airframe to check against the real geometry",
            [mixer_param("PRI", 5, outs[0])],
            lines=ctx.lines,
        )
    return None


def _implied_spin_break(ctx: Context) -> Finding | None:
    """A rotor of the layout the mixer's own columns imply that spins like its neighbours (or
    like the other rotor of its coaxial pair), as a finding."""
    assert ctx.mixer is not None
    primary = ctx.mixer.primary
    found_spins = None if primary is None else spin_breaks(column_rotors(primary))
    if not found_spins:
        return None
    odd = found_spins[0]
    other = "CW" if odd.spin == "CCW" else "CCW"
    if odd.coaxial:
        pair = sorted((odd.output, odd.neighbours[0]))
        message = (
            f"in the layout the mixer's columns imply, the coaxial pair on outputs {pair[0]} "
            f"and {pair[1]} both spin {odd.spin}: a yaw gain of the wrong sign on one of "
            "them, or a rotor spinning the other way?"
        )
        fix = (
            f"find the rotor of the pair that spins {other} and flip the sign of its "
            "PRI_MIXER_5_k; pass --airframe to check against the real geometry"
        )
        names = [mixer_param("PRI", 5, k) for k in pair]
    else:
        near = " and ".join(map(str, odd.neighbours))
        message = (
            f"in the layout the mixer's columns imply, the rotor on output {odd.output} "
            f"spins {odd.spin}, like its neighbours around the hub (outputs {near}): a yaw "
            "gain of the wrong sign, or a rotor spinning the other way?"
        )
        fix = (
            f"if that rotor spins {other}, flip the sign of PRI_MIXER_5_{odd.output}; pass "
            "--airframe to check against the real geometry"
        )
        names = [mixer_param("PRI", 5, odd.output)]
    return make("layout-pattern", message, fix, names, lines=ctx.lines)

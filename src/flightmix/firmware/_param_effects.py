"""What the board does with its own parameters when one is set over MAVLink (``PARAM_SET``).

The single model of the board's side effects (docs/firmware/board.md §6.3, §6.3.1), used to
predict what loading a file does (:mod:`flightmix.firmware._param_diff`) and to order a push
(:mod:`flightmix.board`):

* a value equal to the current one changes nothing (int compare for INT32, float compare for
  REAL32: ``-0.0`` equals ``0.0``, NaN equals nothing);
* ``PRI_MIXER_<r>_<c>`` while ``SECONDARY_MIXER`` is not a valid mixer (not 0..11) is copied into
  ``SEC_MIXER_<r>_<c>``;
* a change of ``PRIMARY_MIXER``, ``SECONDARY_MIXER``, ``USE_MOTOR_PARAM`` or ``RC_F_AXIS``
  re-initialises the mixer (:func:`reinit_changes`): a canned primary (0..10) rewrites
  ``PRI_MIXER_OUT_*``, ``PRI_MIXER_PWM_*`` and every ``PRI_MIXER_<r>_<c>`` with its applied table
  (and every ``SEC_MIXER_<r>_<c>`` too while the secondary is invalid); a custom primary (11)
  copies ``PRI_MIXER_<r>_<c>`` into ``SEC_MIXER_<r>_<c>`` while the secondary is invalid.

Values are Python ``int`` (INT32) and float32-exact ``float`` (REAL32); states are plain
mappings name -> value holding every board parameter.

>>> state = {n: s.default for n, s in SCHEMA.items()}
>>> [name for name, _ in set_changes(state, "PRI_MIXER_2_5", 0.5)]
['SEC_MIXER_2_5', 'PRI_MIXER_2_5']
>>> len(set_changes(state, "PRIMARY_MIXER", 2))  # 16 entries, 16 mirrors, 14 header, itself
47
>>> set_changes(state, "PROP_CT", state["PROP_CT"])
[]
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, MutableMapping

from flightmix.firmware._canned import CUSTOM_MIXER_ID, canned_mixer
from flightmix.params import (
    N_INPUTS,
    N_MIXER_OUTPUTS,
    SCHEMA,
    ParamValue,
    mixer_param,
    output_type_param,
    pwm_rate_param,
)

#: Parameters whose change re-initialises the mixer.
REINIT_PARAMS = frozenset({"PRIMARY_MIXER", "SECONDARY_MIXER", "USE_MOTOR_PARAM", "RC_F_AXIS"})

_PRI_ENTRY = re.compile(r"PRI_MIXER_([0-9])_([0-9])")

Changes = list[tuple[str, ParamValue]]


def same_value(a: ParamValue, b: ParamValue) -> bool:
    """Whether the board treats ``a`` and ``b`` as equal (no change, no echo).

    >>> same_value(0.0, -0.0), same_value(float("nan"), float("nan")), same_value(3, 3)
    (True, False, True)
    """
    return a == b


def verified_equal(a: ParamValue, b: ParamValue) -> bool:
    """Whether a read-back value ``a`` confirms a requested value ``b``.

    As :func:`same_value`, except that two NaNs confirm each other (setting NaN is applied).
    """
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def secondary_valid(state: Mapping[str, ParamValue]) -> bool:
    """Whether SECONDARY_MIXER selects a mixer (0..11); otherwise the primary is mirrored."""
    return 0 <= int(state["SECONDARY_MIXER"]) <= CUSTOM_MIXER_ID


def reinit_changes(state: Mapping[str, ParamValue]) -> Changes:
    """The parameter writes of a mixer re-initialisation (also done silently at every boot).

    Returns ``(name, value)`` for every parameter whose value the re-initialisation changes, in
    the order the firmware writes them (header, primary entries, secondary entries).
    """
    writes: list[tuple[str, ParamValue]] = []
    primary = int(state["PRIMARY_MIXER"])
    mirror = not secondary_valid(state)
    if 0 <= primary < CUSTOM_MIXER_ID:
        table = canned_mixer(primary)
        for i in range(N_MIXER_OUTPUTS):
            writes.append((output_type_param(i), int(table.output_types[i])))
        for i in range(N_MIXER_OUTPUTS):
            writes.append((pwm_rate_param(i), float(table.pwm_rate_hz[i])))
        for b in range(N_MIXER_OUTPUTS):
            for a in range(N_INPUTS):
                writes.append((mixer_param("PRI", a, b), float(table.matrix[a, b])))
        if mirror:
            for b in range(N_MIXER_OUTPUTS):
                for a in range(N_INPUTS):
                    writes.append((mixer_param("SEC", a, b), float(table.matrix[a, b])))
    elif primary == CUSTOM_MIXER_ID and mirror:
        for b in range(N_MIXER_OUTPUTS):
            for a in range(N_INPUTS):
                writes.append((mixer_param("SEC", a, b), state[mixer_param("PRI", a, b)]))
    return [(n, v) for n, v in writes if not same_value(state[n], v)]


def set_changes(state: Mapping[str, ParamValue], name: str, value: ParamValue) -> Changes:
    """Every parameter a ``PARAM_SET(name, value)`` changes, in the order the board echoes them.

    The set parameter itself comes last; an empty list means the value was already equal (no
    echo). ``state`` is not modified (see :func:`apply_set`).
    """
    if same_value(state[name], value):
        return []
    new = dict(state)
    new[name] = value
    out: Changes = []
    m = _PRI_ENTRY.fullmatch(name)
    if m is not None and not secondary_valid(new):
        sec = mixer_param("SEC", int(m.group(1)), int(m.group(2)))
        if not same_value(new[sec], value):
            new[sec] = value
            out.append((sec, value))
    if name in REINIT_PARAMS:
        for n, v in reinit_changes(new):
            new[n] = v
            out.append((n, v))
    out.append((name, value))
    return out


def apply_set(state: MutableMapping[str, ParamValue], name: str, value: ParamValue) -> Changes:
    """:func:`set_changes`, applied to ``state`` in place; returns the changes."""
    changes = set_changes(state, name, value)
    for n, v in changes:
        state[n] = v
    return changes


def full_state(values: Mapping[str, ParamValue]) -> dict[str, ParamValue]:
    """Every board parameter: ``values`` where given, the firmware default otherwise."""
    state = {n: s.default for n, s in SCHEMA.items()}
    state.update({n: v for n, v in values.items() if n in SCHEMA})
    return state

"""``layout-pattern`` from the layout a custom mixer implies (issue 13 item 3): without an
airframe, a rotor that spins like its neighbours (or like the other rotor of its coaxial pair)
is reported even when the motors are numbered unlike any canned layout."""

from __future__ import annotations

import numpy as np
import pytest

from flightmix import ParamSet, canned_mixer, check_params
from flightmix.analysis._layout import column_rotors, infer_rotors, spin_breaks
from flightmix.firmware._selection import selection_params

#: Outputs of each rotor in a numbering no canned layout uses (not one swap away either).
ORDER = {
    "hex_x": [3, 0, 5, 1, 4, 2],
    "y6": [2, 3, 0, 1, 5, 4],
    "octo_plus": [7, 0, 6, 1, 5, 2, 4, 3],
}


def _custom(name: str, flip_yaw_of: int | None = None) -> ParamSet:
    """The canned ``name`` as a custom mixer with its columns renumbered by :data:`ORDER`."""
    table = canned_mixer(name)
    order = ORDER[name]
    base = ParamSet.from_mapping(selection_params(table))
    values: dict[str, object] = {"PRIMARY_MIXER": 11, "SECONDARY_MIXER": 11}
    for col, out in enumerate(order):
        values[f"PRI_MIXER_OUT_{out}"] = 2
        values[f"PRI_MIXER_PWM_{out}"] = 490.0
        for a in range(10):
            gain = float(table.matrix[a, col])
            if a == 5 and out == flip_yaw_of:
                gain = -gain
            values[f"PRI_MIXER_{a}_{out}"] = gain
            values[f"SEC_MIXER_{a}_{out}"] = gain
    return base.updated(values)


def _layout_findings(params: ParamSet) -> list[str]:
    return [f"{f.rule}: {f.message}" for f in check_params(params) if f.rule.startswith("layout")]


@pytest.mark.parametrize("name", sorted(ORDER))
def test_every_canned_layout_follows_its_spin_pattern(name: str) -> None:
    assert spin_breaks(column_rotors(canned_mixer(name))) == []
    assert spin_breaks(infer_rotors(canned_mixer(name))) == []
    found = _layout_findings(_custom(name))
    assert len(found) == 1 and found[0].startswith("layout-unchecked"), found


@pytest.mark.parametrize("name", sorted(ORDER))
def test_a_flipped_yaw_gain_breaks_the_implied_layout(name: str) -> None:
    out = ORDER[name][2]
    found = _layout_findings(_custom(name, flip_yaw_of=out))
    assert len(found) == 1 and found[0].startswith("layout-pattern"), found
    if name == "y6":  # which rotor of the pair is wrong, the mixer cannot tell
        assert f"the coaxial pair on outputs {out} and {out + 1} both spin" in found[0]
    else:
        assert f"the rotor on output {out} spins" in found[0]
        assert "neighbours around the hub" in found[0]


def test_the_inferred_spins_are_the_canned_tables() -> None:
    for name in ORDER:
        spins = [r.spin for r in infer_rotors(canned_mixer(name))]
        qz = canned_mixer(name).matrix[5]
        motors = [i for i, t in enumerate(canned_mixer(name).output_types) if t.name == "MOTOR"]
        assert spins == ["CCW" if qz[i] > 0 else "CW" for i in motors]
        assert np.all(qz[motors] != 0)

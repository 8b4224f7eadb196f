"""Every swap of two motor (or servo) outputs of every canned mixer and example airframe is
named: ``airframe-swapped`` with that pair, or, where the swap is the same as one row's sign
flipped (a plus quad's front and back motors), that sign finding saying so. Nothing else about
the airframe is reported."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

import flightmix
from flightmix.firmware._canned import CANNED_NAMES, canned_mixer
from flightmix.firmware._selection import mode_params
from flightmix.firmware._tables import MixerTable, OutputType
from flightmix.params._paramset import ParamSet

ROOT = Path(__file__).resolve().parents[2]
AIRFRAME_FILES = sorted((ROOT / "examples" / "airframes").glob("*.yaml"))
CANNED = [n for n in CANNED_NAMES if n != "esc_calibration"]


def _custom(table: MixerTable) -> dict[str, object]:
    values: dict[str, object] = {"PRIMARY_MIXER": 11, "FAILSAFE_THR": 0.3}
    for b in range(10):
        values[f"PRI_MIXER_OUT_{b}"] = int(table.output_types[b])
        values[f"PRI_MIXER_PWM_{b}"] = float(table.pwm_rate_hz[b])
        for a in range(10):
            values[f"PRI_MIXER_{a}_{b}"] = float(table.matrix[a, b])
    return values


def _source(name: str) -> tuple[ParamSet, str, MixerTable]:
    if name in CANNED:
        table = canned_mixer(name)
        params = ParamSet.empty().updated({**mode_params(table.id), **_custom(table)})
        return params, name, table
    path = ROOT / "examples" / "airframes" / name
    design = flightmix.design_mixer(flightmix.load_airframe(path), normalised=True)
    return design.params, str(path), design.table


def _pairs(table: MixerTable) -> list[tuple[int, int]]:
    driven = [
        b for b in range(10)
        if table.output_types[b] in (OutputType.MOTOR, OutputType.SERVO)
        and np.any(table.matrix[:6, b] != 0)
    ]  # fmt: skip
    return [
        (b, c) for b, c in itertools.combinations(driven, 2)
        if table.output_types[b] == table.output_types[c]
        and not np.allclose(table.matrix[:, b], table.matrix[:, c])
    ]  # fmt: skip


def _airframe_findings(params: ParamSet, airframe: str) -> list[flightmix.Finding]:
    found = flightmix.check_params(params, airframe=airframe)
    return [f for f in found if f.rule.startswith("airframe")]


@pytest.mark.parametrize("name", CANNED + [p.name for p in AIRFRAME_FILES])
def test_every_pair_swap_is_named(name: str) -> None:
    params, airframe, table = _source(name)
    assert _airframe_findings(params, airframe) == []
    pairs = _pairs(table)
    assert pairs
    missed = []
    for b, c in pairs:
        swap = {}
        for a in range(10):
            swap[f"PRI_MIXER_{a}_{b}"] = float(table.matrix[a, c])
            swap[f"PRI_MIXER_{a}_{c}"] = float(table.matrix[a, b])
        found = _airframe_findings(params.updated(swap), airframe)
        named = [
            f for f in found
            if f"outputs {b} and {c} are swapped" in f.message
            or f"the same as outputs {b} and {c} swapped" in f.message
        ]  # fmt: skip
        if len(named) != 1 or len(found) != 1:
            missed.append((b, c, [f.rule for f in found]))
    assert missed == []

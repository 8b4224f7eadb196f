"""The Python API of the design: exports, doctests, airframes built in code."""

from __future__ import annotations

import doctest
import importlib

import numpy as np
import pytest

import flightmix
from flightmix.design import Airframe, Surface, design_mixer, ring_rotors


def test_exported_from_flightmix() -> None:
    for name in ("Airframe", "Design", "design_mixer", "load_airframe"):
        assert name in flightmix.__all__ and getattr(flightmix, name) is not None
    assert flightmix.Airframe is Airframe and flightmix.design_mixer is design_mixer


@pytest.mark.parametrize("module_name", ["flightmix.design._design", "flightmix.model._airframe"])
def test_doctests(module_name: str) -> None:
    result = doctest.testmod(importlib.import_module(module_name), verbose=False, report=True)
    assert result.attempted > 0 and result.failed == 0


def test_design_from_rotor_lists() -> None:
    rotors = ring_rotors(6, 0.3, 30.0, ["CCW", "CW"] * 3)
    af = Airframe("hex", rotors, mass_kg=2.5, battery_max_v=22.2)
    d = flightmix.design_mixer(af)
    assert isinstance(d, flightmix.Design)
    assert isinstance(d.table, flightmix.MixerTable) and d.table.id == 11
    assert isinstance(d.params, flightmix.ParamSet)
    assert d.report.hover is not None and d.report.hover.feasible
    assert d.table.matrix.dtype == np.float32 and d.table.matrix.shape == (10, 10)
    assert "hover at 2.5 kg" in d.report.text()


def test_servo_only_airframe() -> None:
    # A glider: servos only, no thrust to command; torques only.
    glider = Airframe(
        "glider",
        (),
        (
            Surface("aileron", 0, torque_per_unit=(2.0, 0, 0)),
            Surface("elevator", 1, torque_per_unit=(0, 1.5, 0)),
            Surface("rudder", 3, torque_per_unit=(0, 0, 0.8)),
        ),
        mass_kg=1.0,
    )
    d = design_mixer(glider, normalised=True)
    assert d.controllability.controlled == ("Qx", "Qy", "Qz")
    assert d.params["NUM_MOTORS"] == 0 and d.params["FIXED_WING"] == 1
    assert d.table.matrix[3, 0] == 1 and d.table.matrix[5, 3] == 1
    assert d.report.hover is None and d.report.thrust is None


def test_checked_is_idempotent() -> None:
    af = Airframe.from_lists(
        [[0.2, 0.2, 0], [-0.2, 0.2, 0], [-0.2, -0.2, 0], [0.2, -0.2, 0]],
        ["ccw", "cw", "ccw", "cw"],
        axes=[[0, 0, -2]] * 4,
    )
    once = af.checked()
    assert [r.spin for r in once.rotors] == ["CCW", "CW", "CCW", "CW"]
    assert once.rotors[0].axis == (0.0, 0.0, -1.0) and len(once.warnings) == 4
    assert once.checked() == once and once.checked().warnings == once.warnings


def test_the_hover_balance_names_an_idling_pushers_force() -> None:
    # issue 13 item 4: "thrust up 58.84 N for a weight of 58.84 N (error 0.996 %)" hid that the
    # error is the idling pusher's forward force, not a vertical imbalance.
    from pathlib import Path

    from flightmix.design._design import design_mixer
    from flightmix.formats._flightmix_file import load_airframe

    path = Path(__file__).resolve().parents[2] / "examples/airframes/quadplane.yaml"
    d = design_mixer(load_airframe(path))
    h = d.hover
    assert h is not None and h.idling
    text = d.report.text()
    line = next(x for x in text.splitlines() if "thrust up" in x)
    fx = h.wrench[0]
    assert fx > 0.0
    assert f"Fx {fx:.4g} N" in line
    assert "vertical error" in line
    vertical = abs(-h.wrench[2] - h.weight_n) / h.weight_n
    assert vertical < 1e-4 < h.thrust_error  # the figure's error is horizontal
    assert f"force error {100 * h.thrust_error:.3g} % of the weight" in line

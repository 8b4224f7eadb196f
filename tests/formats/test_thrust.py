"""Thrust-curve models and their fits (``flightmix convert --thrust-curve``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flightmix.cli import main
from flightmix.formats._thrust import (
    ardupilot_curve,
    betaflight_curve,
    fit,
    model_curve,
    px4_curve,
)

U = np.linspace(0.0, 1.0, 11)


def test_px4_and_ardupilot_curves() -> None:
    assert np.allclose(px4_curve(0.3)(U), 0.7 * U + 0.3 * U**2)
    ap = ardupilot_curve(0.65, 0.15, 0.95)(np.array([0.1, 0.15, 0.55, 0.95, 1.0]))
    assert np.allclose(ap, [0.0, 0.0, 0.35 * 0.5 + 0.65 * 0.25, 1.0, 1.0])


def test_betaflight_curve_inverts_its_linearisation() -> None:
    k = 0.4
    y = np.linspace(0.0, 1.0, 21)
    u = y * (1.0 + k * (1.0 - y) ** 2)
    assert np.allclose(betaflight_curve(40.0)(u), y, atol=1e-6)


@pytest.mark.parametrize(
    ("spec", "target", "value"),
    [
        ("px4:0.3", "px4", 0.3),
        ("ardupilot:0.65", "ardupilot", 0.65),
        ("betaflight:20", "betaflight", 20.0),
    ],
)
def test_a_model_fitted_to_itself_is_exact(spec: str, target: str, value: float) -> None:
    result = fit(model_curve(spec)[1], target)
    assert result.value == pytest.approx(value, abs=1e-5)
    assert result.rms_error < 1e-6 and result.max_error < 1e-6


def test_rosflight_motor_model_without_losses_is_a_pure_square(tmp_path: Path) -> None:
    # R = 0: V = K_V Omega, so Omega is linear in the command and thrust goes as u^2.
    frame = tmp_path / "ideal.yaml"
    frame.write_text(
        "mass_kg: 1\nbattery_max_v: 12\npropeller: {diameter_m: 0.2, ct: 0.1, cq: 0.01}\n"
        "motor: {resistance_ohm: 0, kv_v_s_per_rad: 0.01, no_load_current_a: 0.5}\n"
        "rotors:\n  - {output: 0, position_m: [0, 0, 0], spin: CCW}\n"
    )
    result = fit(model_curve(str(frame))[1], "px4")
    assert result.value == pytest.approx(1.0, abs=1e-6) and result.max_error < 1e-9


def test_command_prints_the_fit_and_its_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["convert", "--thrust-curve", "px4:0.5", "--to", "betaflight", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["parameter"] == "thrust_linear" and 0 < report["value"] < 150
    assert report["rms_error"] <= report["max_error"] < 0.05


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--thrust-curve", "px4:abc", "--to", "ardupilot"], "expected numbers"),
        (["--thrust-curve", "px4:2", "--to", "ardupilot"], "THR_MDL_FAC must be 0..1"),
        (["--thrust-curve", "px4:0.2"], "name the target model with --to"),
        (["--thrust-curve", "px4:0.2", "--to", "rosflight"], "convert to px4, ardupilot"),
    ],
)
def test_bad_models_are_one_line_exit_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["convert", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1

"""A parameter set enters ``simulate`` once and its firmware-equivalent ``Mixer`` is built once
per run (issue 23): the strategy allocator, the preflight check and the flight share it."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from flightmix.cli import main
from flightmix.design import Airframe, design_mixer
from flightmix.firmware._mixer import Mixer
from flightmix.formats._flightmix_file import load_airframe
from flightmix.params import save_params
from flightmix.params._paramset import ParamSet
from flightmix.sim import builtin_scenario, simulate

AIRFRAMES = Path(__file__).resolve().parents[2] / "examples" / "airframes"


@pytest.fixture(scope="module")
def quad() -> Airframe:
    return load_airframe(AIRFRAMES / "quad_x.yaml")


@pytest.fixture(scope="module")
def quad_params(quad: Airframe) -> ParamSet:
    return design_mixer(quad).params.updated({"FAILSAFE_THR": 0.3})


@pytest.fixture
def built(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[ParamSet]]:
    """The parameter set of every Mixer constructed while the test runs."""
    seen: list[ParamSet] = []
    original = Mixer.__init__

    def counting(self: Mixer, params: object = None) -> None:
        original(self, params)  # type: ignore[arg-type]
        seen.append(self.params)

    monkeypatch.setattr(Mixer, "__init__", counting)
    yield seen


@pytest.mark.parametrize("allocator", ["firmware", "px4"])
def test_simulate_builds_the_mixer_once(
    allocator: str, quad: Airframe, quad_params: ParamSet, built: list[ParamSet]
) -> None:
    hover = builtin_scenario("hover").with_duration(0.5)
    r = simulate(quad_params, quad, hover, allocator=allocator)
    assert len(built) == 1
    mixer = Mixer(quad_params)
    built.clear()
    again = simulate(mixer, quad, hover, allocator=allocator)  # given the mixer: builds none
    assert built == []
    assert np.array_equal(r.raw, again.raw) and np.array_equal(r.position_m, again.position_m)


def test_the_sim_command_builds_the_mixer_of_its_parameter_set_once(
    quad_params: ParamSet, tmp_path: Path, built: list[ParamSet]
) -> None:
    """The preflight check and the flight use one mixer (the check also designs the airframe's
    own mixer to compare, and probes a copy without idle: other parameter sets)."""
    path = tmp_path / "quad.yaml"
    save_params(quad_params, path)
    argv = ["sim", str(path), "--airframe", str(AIRFRAMES / "quad_x.yaml"), "--duration", "2",
            "--allocator", "px4"]  # fmt: skip
    assert main(argv) == 0
    assert sum(1 for p in built if p == quad_params) == 1

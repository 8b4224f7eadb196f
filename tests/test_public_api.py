"""The public API: exported names, the parameter defaults, and the doctests of the core modules."""

from __future__ import annotations

import doctest
import importlib
import inspect

import pytest

import flightmix
from flightmix import ParamSet
from flightmix.params._schema import MAX_NAME_LENGTH, SCHEMA

DOCTEST_MODULES = [
    "flightmix.errors",
    "flightmix.params._schema",
    "flightmix.firmware._tables",
    "flightmix.firmware._canned",
    "flightmix.firmware._mixer",
    "flightmix.params._paramset",
    "flightmix.firmware._f32",
    "flightmix.firmware._rc",
    "flightmix.firmware._controller",
    "flightmix.firmware._flight_controller",
]


def test_all_names_exist():
    assert len(flightmix.__all__) == len(set(flightmix.__all__))
    for name in flightmix.__all__:
        assert hasattr(flightmix, name), name
        assert getattr(flightmix, name) is not None, name
    assert isinstance(flightmix.__version__, str) and flightmix.__version__


def test_exported_objects():
    assert inspect.isclass(flightmix.Mixer) and callable(flightmix.canned_mixer)
    for err in ("MixerError", "ParamError", "ParamFileError"):
        assert issubclass(getattr(flightmix, err), flightmix.FlightmixError)
    assert issubclass(flightmix.ParamFileError, flightmix.ParamError)
    assert issubclass(flightmix.FlightmixError, Exception)
    assert [t.name for t in flightmix.OutputType] == ["AUX", "SERVO", "MOTOR", "GPIO"]
    assert [int(t) for t in flightmix.OutputType] == [0, 1, 2, 3]


def test_defaults_have_333_parameters():
    d = ParamSet.defaults()
    assert len(d) == 333
    assert len(SCHEMA) == 333
    assert list(d) == list(SCHEMA)
    assert len({s.id for s in SCHEMA.values()}) == 333
    for name, spec in SCHEMA.items():
        assert len(name) <= MAX_NAME_LENGTH, name
        assert spec.kind in ("int", "float")
        assert d.type_code(name) == {"int": 6, "float": 9}[spec.kind]
        assert d[name] == spec.default
        assert isinstance(d[name], int if spec.kind == "int" else float), name
    # Every mixer parameter the firmware reads exists (section 6 of the reference).
    for a in range(10):
        for b in range(10):
            assert SCHEMA[f"PRI_MIXER_{a}_{b}"].kind == "float"
            assert SCHEMA[f"SEC_MIXER_{a}_{b}"].kind == "float"
    for i in range(10):
        assert SCHEMA[f"PRI_MIXER_OUT_{i}"].kind == "int"
        assert SCHEMA[f"PRI_MIXER_PWM_{i}"].kind == "float"
        assert f"SEC_MIXER_OUT_{i}" not in SCHEMA and f"SEC_MIXER_PWM_{i}" not in SCHEMA


@pytest.mark.parametrize("module_name", DOCTEST_MODULES)
def test_doctests(module_name):
    module = importlib.import_module(module_name)
    result = doctest.testmod(module, verbose=False, report=True)
    assert result.attempted > 0, f"{module_name} has no doctests"
    assert result.failed == 0, f"{result.failed} of {result.attempted} doctests failed"

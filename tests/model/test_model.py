"""The model layer: the airframe value's plain form, the one motor model, the one vehicle."""

from __future__ import annotations

import doctest
import importlib
import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from flightmix import Mixer, ParamSet
from flightmix.check._context import max_thrust, motor_speed
from flightmix.design._maths import full_scale, omega_for_voltage, voltage_for_omega
from flightmix.firmware import _kernel as k
from flightmix.formats._flightmix_file import load_airframe, loads_airframe
from flightmix.model._airframe import Airframe, AirframeError, Motor, Propeller, Rotor
from flightmix.model._motor import MotorModel, RotorModel
from flightmix.model._vehicle import vehicle_of_airframe, vehicle_of_table

ROOT = Path(__file__).resolve().parents[2]
AIRFRAMES = sorted((ROOT / "examples" / "airframes").glob("*.yaml"))


@pytest.mark.parametrize(
    "module_name",
    [
        "flightmix.model._constants",
        "flightmix.model._motor",
        "flightmix.model._airframe",
        "flightmix.model._vehicle",
        "flightmix.analysis._authority",
        "flightmix.alloc._saturation",
    ],
)
def test_doctests(module_name: str) -> None:
    result = doctest.testmod(importlib.import_module(module_name), verbose=False, report=True)
    assert result.attempted > 0 and result.failed == 0


# -- the airframe as plain data -----------------------------------------------------------------
@pytest.mark.parametrize("path", AIRFRAMES, ids=lambda p: p.stem)
def test_to_dict_round_trip_is_exact(path: Path) -> None:
    for af in (load_airframe(path), load_airframe(path).checked()):
        data = af.to_dict()
        assert json.loads(json.dumps(data)) == data  # plain JSON
        back = Airframe.from_dict(json.loads(json.dumps(data)), source=af.source)
        assert back == af
        assert back.to_dict() == data


@pytest.mark.parametrize("path", AIRFRAMES, ids=lambda p: p.stem)
def test_to_dict_is_the_airframe_file_format(path: Path) -> None:
    af = load_airframe(path).checked()
    text = yaml.safe_dump(af.to_dict(), sort_keys=False)
    again = loads_airframe(text, str(path), default_name="other").checked()
    assert again == af


def test_to_dict_keeps_per_rotor_parts_and_omits_absent_ones() -> None:
    own = Propeller(0.2, 0.1, 0.005)
    af = Airframe(
        "x",
        (
            Rotor((0.1, 0.0, 0.0), (0.0, 0.0, -1.0), "CCW", 0, propeller=own, name="front"),
            Rotor((-0.1, 0.0, 0.0), (0.0, 0.0, -1.0), "CW", 3),
        ),
        mass_kg=1.5,
    )
    d = af.to_dict()
    assert d["flightmix_airframe"] == 1 and d["mass_kg"] == 1.5
    assert d["rotors"][0]["propeller"] == {"diameter_m": 0.2, "ct": 0.1, "cq": 0.005}
    assert d["rotors"][0]["name"] == "front"
    assert "propeller" not in d["rotors"][1] and "name" not in d["rotors"][1]
    assert set(d) >= {"name", "rotors", "surfaces", "propeller", "motor", "allow_uncontrolled"}
    assert "source" not in d and "warnings" not in d and "lines" not in d
    assert Airframe.from_dict(d) == af


def test_from_dict_errors() -> None:
    good = Airframe.from_lists([[0.2, 0, 0], [-0.2, 0, 0]], ["CCW", "CW"]).to_dict()
    with pytest.raises(AirframeError, match=r"^f.json: rotors\[1\].colour: unknown field"):
        bad = json.loads(json.dumps(good))
        bad["rotors"][1]["colour"] = "red"
        Airframe.from_dict(bad, source="f.json")
    with pytest.raises(AirframeError, match="format version 2"):
        Airframe.from_dict({**good, "flightmix_airframe": 2})
    with pytest.raises(AirframeError, match="motor: expected a mapping"):
        Airframe.from_dict({**good, "motor": 3})
    with pytest.raises(AirframeError, match="missing rotors"):
        Airframe.from_dict({"name": "nothing"})


# -- the one motor model --------------------------------------------------------------------------
def test_every_user_of_the_motor_model_agrees() -> None:
    prop, motor, rho, volts = Propeller(0.254, 0.11, 0.0072), Motor(0.12, 0.0104, 0.5), 1.2, 16.8
    model = RotorModel.of(prop, motor, rho)
    omega = model.omega(volts)
    assert omega > 0 and model.voltage(omega) == pytest.approx(volts, rel=1e-14)
    assert omega_for_voltage(prop, motor, rho, volts) == omega
    assert voltage_for_omega(prop, motor, rho, omega) == model.voltage(omega)
    assert full_scale([prop], [motor], rho, volts, 1).tolist() == [omega**2, 1.0]
    assert motor_speed(RotorModel(0.12, 0.0104, 0.5, 0.254, 0.0, 0.0072, rho), volts) == omega
    assert model.omega(motor.resistance_ohm * motor.no_load_current_a) == 0.0
    bank = MotorModel.of([model, model], volts)
    raw = np.array([[1.0, 0.5]])
    assert bank.omega_squared(raw)[0].tolist() == [omega**2, model.omega(volts / 2) ** 2]


def test_firmware_maximum_thrust_from_the_model() -> None:
    params = ParamSet.empty()
    model = RotorModel.from_params(params, 1.225)
    want = model.thrust_gain * model.omega(params.float_value("BATT_VOLT_MAX")) ** 2
    assert max_thrust(params) == want * params.int_value("NUM_MOTORS")


def test_the_kernel_constants_come_from_the_one_model() -> None:
    af = load_airframe(AIRFRAMES[[p.stem for p in AIRFRAMES].index("quad_x")])
    from flightmix.design import design_mixer

    design = design_mixer(af)
    mixer = Mixer(design.params)
    c1, k0, kv = RotorModel.from_params(design.params, 1.0).firmware_constants()
    assert mixer._fcfg[k.F_MOTOR_C1] == np.float32(c1)
    assert mixer._fcfg[k.F_MOTOR_K0] == np.float32(k0)
    assert mixer._fcfg[k.F_MOTOR_KV] == np.float32(kv)
    # The kernel's float32 throttle for Omega^2 equals the model's voltage over the battery.
    model = RotorModel.of(design.airframe.propeller, design.airframe.motor, af.air_density)
    u = np.zeros(6)
    u[2] = -af.mass_kg * 9.80665
    out = mixer.mix(u, battery_voltage=af.battery_max_v, rho=af.air_density)
    w2 = design.mixer[:4] @ u
    want = [model.voltage(math.sqrt(x)) / af.battery_max_v for x in w2]
    rotor_outputs = [r.output for r in design.airframe.rotors]
    assert out.raw[rotor_outputs].tolist() == pytest.approx(want, rel=2e-6)


# -- the vehicle ----------------------------------------------------------------------------------
def test_failed_actuators_give_nothing() -> None:
    af = load_airframe(AIRFRAMES[[p.stem for p in AIRFRAMES].index("quad_x")])
    vehicle = vehicle_of_airframe(af)
    raw = np.zeros((1, 14))
    raw[0, list(vehicle.columns)] = 0.5
    whole = vehicle.wrench(raw)[0]
    broken = vehicle.with_failed([vehicle.columns[0]])
    assert broken.failed == (True, False, False, False)
    part = broken.wrench(raw)[0]
    one = vehicle.effectiveness[:, 0] * vehicle.actuator_values(raw)[0, 0]
    assert np.allclose(part, whole - one)
    lower, upper = broken.bounds(idle=0.1)
    assert lower[0] == upper[0] == 0.0 and upper[1] > lower[1] > 0.0
    with pytest.raises(ValueError, match="drive no actuator"):
        vehicle.with_failed([9])


def test_canned_table_bounds_in_throttle() -> None:
    from flightmix import canned_mixer

    vehicle = vehicle_of_table(canned_mixer("quad_x"))
    lower, upper = vehicle.bounds(idle=0.1)
    assert lower.tolist() == [0.1] * 4 and upper.tolist() == [1.0] * 4
    same = replace(vehicle, failed=(False,) * 4)
    assert np.array_equal(same.active_effectiveness(), vehicle.effectiveness)

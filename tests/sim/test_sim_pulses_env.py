"""The closed-loop sim as rosflight_sim's loop runs it (issue 25, items 3 and 4): motors driven by
the whole-microsecond pulse widths the board emits, and the air density and battery voltage the
firmware measures.

The vehicle is rosflight_sim's shipped ``multirotor_dynamics.yaml`` (tests/data) converted, with
a mixer designed for it; nothing is typed in from that file.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from flightmix.cli import main
from flightmix.design import Airframe, design_mixer
from flightmix.errors import ScenarioError
from flightmix.firmware._mixer import Mixer
from flightmix.formats import _rosflight_sim as rs
from flightmix.formats._flightmix_file import load_airframe
from flightmix.params._paramset import ParamSet
from flightmix.sim import _cycle as cy
from flightmix.sim import _physics as ph
from flightmix.sim import builtin_scenario, sim_vehicle, simulate
from flightmix.sim._scenario import (
    NEUTRAL_RC_US,
    Event,
    Scenario,
    air_density_at,
    passthrough,
)
from flightmix.sim._scenario_file import loads_scenario

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "rosflight_sim_multirotor_dynamics.yaml"
#: rosflight_sim's loop: its origin's altitude (m) and the battery its sensor reports (V).
RS_FIELD_ALTITUDE_M = 1387.0
RS_BATTERY_V = 23.0


@pytest.fixture(scope="module")
def vehicle() -> tuple[Airframe, ParamSet]:
    af = rs.read(DATA.read_text(), str(DATA), "rosflight_sim").airframe.checked()
    return af, design_mixer(af).params.updated({"FAILSAFE_THR": 0.3})


# -- pulse widths ----------------------------------------------------------------------------
def test_pulse_width_is_the_firmwares_truncation() -> None:
    assert cy.pulse_width_us(0.4799) == 1479 and cy.pulse_width_us(0.47999) == 1479
    assert cy.pulse_width_us(0.0) == 1000 and cy.pulse_width_us(1.0) == 2000
    assert cy.pulse_width_us(-0.2) == 1000 and cy.pulse_width_us(1.7) == 2000
    assert cy.pulse_width_us(math.nan) == 1000
    assert cy.motor_command_from_pwm(1479) == pytest.approx(0.479, abs=1e-15)
    assert cy.servo_command_from_pwm(1500) == 0.0 and cy.servo_command_from_pwm(1000) == -1.0
    drive = cy.pulse_drive(np.array([[1000, 1479, 2000] + [1500] * 11], dtype=np.int32))
    assert drive.dtype == np.float32
    assert drive[0, :3].tolist() == [0.0, np.float32(0.479), 1.0]


@pytest.mark.parametrize("pulses", [True, False])
def test_rotors_spin_at_the_pulse_widths_command(
    vehicle: tuple[Airframe, ParamSet], pulses: bool
) -> None:
    """Each cycle's rotor speed is the steady speed at the command the ESC reads from the
    previous cycle's pulse width (``pulse_widths=True``), or at the raw output (False)."""
    af, params = vehicle
    af = dataclasses.replace(af, propeller=dataclasses.replace(af.propeller, ct_poly=None,
                                                               cq_poly=None))  # fmt: skip
    veh = sim_vehicle(af)
    r = simulate(params, af, builtin_scenario("hover").with_duration(3.0), pulse_widths=pulses)
    assert r.flew, r.reason
    rows = np.nonzero(r.armed[:-1] & (r.raw[:-1, 0] > 0.2))[0]
    assert rows.size > 1000
    worst_pulse = worst_raw = 0.0
    for k in rows:
        raw = float(r.raw[k, 0])
        esc = np.float32(cy.motor_command_from_pwm(cy.pulse_width_us(raw)))  # the kernel's
        at_pulse = ph.steady_omega(veh.rotors, 0, float(esc) * veh.battery_v)
        at_raw = ph.steady_omega(veh.rotors, 0, float(np.float32(raw)) * veh.battery_v)
        got = float(r.omega_rad_s[k + 1, 0])
        worst_pulse = max(worst_pulse, abs(got - at_pulse))
        worst_raw = max(worst_raw, abs(got - at_raw))
    print(f"pulses={pulses}: |omega - at pulse| {worst_pulse:.2e}, at raw {worst_raw:.2e}")
    if pulses:
        assert worst_pulse < 1e-9 < 1e-2 < worst_raw
    else:
        assert worst_raw < 1e-9 < 1e-2 < worst_pulse


def test_hover_throttle_moves_by_the_quantisation(vehicle: tuple[Airframe, ParamSet]) -> None:
    """The ESC reads ``trunc(1000 raw) / 1000``: up to a microsecond of thrust (0.14 N at this
    vehicle's hover) is lost, so the loop hovers on a raw output a fraction of a step higher."""
    af, params = vehicle
    veh = sim_vehicle(af)
    hover = builtin_scenario("hover").with_duration(6.0)
    quantised = simulate(params, af, hover).metrics["hover_throttle"]
    smooth = simulate(params, af, hover, pulse_widths=False).metrics["hover_throttle"]
    step = 1e-3  # one microsecond of a 1000 us range
    shift = quantised - smooth
    w0 = ph.steady_omega(veh.rotors, 0, smooth * veh.battery_v)
    w1 = ph.steady_omega(veh.rotors, 0, (smooth + step) * veh.battery_v)
    per_us = 4 * (ph.rotor_load(veh.rotors, 0, w1)[0] - ph.rotor_load(veh.rotors, 0, w0)[0])
    print(f"hover throttle {quantised:.5f} with pulse widths, {smooth:.5f} without "
          f"(+{shift / step:.2f} us); {per_us:.3f} N per us at hover")  # fmt: skip
    assert round(per_us, 2) == 0.14
    assert 0.1 * step < shift <= step


# -- the environment the firmware sees -------------------------------------------------------
def test_field_altitude_gives_the_barometers_density() -> None:
    """rosflight_sim's origin at 1387 m: the firmware's 1.070 kg/m^3 (its barometer formula)."""
    assert air_density_at(0.0) == pytest.approx(1.225, rel=1e-12)
    assert round(air_density_at(RS_FIELD_ALTITUDE_M), 3) == 1.070
    s = Scenario("s", field_altitude_m=RS_FIELD_ALTITUDE_M)
    assert s.sensed_air_density(1.225) == air_density_at(RS_FIELD_ALTITUDE_M)
    assert Scenario("s", firmware_air_density=1.1).sensed_air_density(1.225) == 1.1
    assert Scenario("s").sensed_air_density(1.2) == 1.2


def _hover_thrust_scenario(af: Airframe, **env: float) -> Scenario:
    """Pass-through of the hover thrust ``m g`` (N) to the mixer, armed on the ground."""
    u = [0.0, 0.0, -af.mass_kg * af.gravity_m_s2] + [0.0] * 7
    events = (
        Event(0.0, "rc", {"us": list(NEUTRAL_RC_US)}),
        passthrough(0.0, u),
        Event(0.05, "arm", {}),
    )
    return Scenario("hover-thrust", duration_s=0.6, events=events, **env)


def test_rosflight_sims_loop_is_reproduced(vehicle: tuple[Airframe, ParamSet]) -> None:
    """The hover thrust through the firmware's mixer: 0.480 at 1.225 kg/m^3 and 24 V (the
    airframe's), 1499 us = 0.499 with the barometer at 1387 m and a 23.0 V battery (the issue's
    numbers); with those the vehicle climbs on its 'hover' command, without it stays down."""
    af, params = vehicle
    mixer = Mixer(params)
    wrench = [0.0, 0.0, -af.mass_kg * af.gravity_m_s2, 0.0, 0.0, 0.0]
    default = simulate(params, af, _hover_thrust_scenario(af))
    env = {"field_altitude_m": RS_FIELD_ALTITUDE_M, "firmware_battery_v": RS_BATTERY_V}
    as_rs = simulate(params, af, _hover_thrust_scenario(af, **env))
    raw_default = default.raw[default.armed][5, 0]
    raw_rs = as_rs.raw[as_rs.armed][5, 0]
    assert raw_default == mixer.mix(wrench, battery_voltage=af.battery_max_v).raw[0]
    want = mixer.mix(wrench, battery_voltage=RS_BATTERY_V, rho=air_density_at(1387.0)).raw[0]
    assert raw_rs == want
    print(f"hover thrust: raw {raw_default:.4f} (1.225, 24 V), {raw_rs:.4f} (1.070, 23 V) "
          f"= {cy.pulse_width_us(raw_rs)} us")  # fmt: skip
    assert round(float(raw_default), 3) == 0.480
    assert cy.motor_command_from_pwm(cy.pulse_width_us(raw_rs)) == pytest.approx(0.499, abs=1e-12)
    assert default.final["position_m"][2] == 0.0  # on the ground: 1479 us is just short
    assert as_rs.final["velocity_m_s"][2] < -0.1  # climbing


def test_battery_option_is_what_the_firmware_divides_by(vehicle: tuple[Airframe, ParamSet]) -> None:
    """The firmware's battery voltage changes the output, not the physics' battery: the same
    output at a lower sensed voltage is larger by the ratio (motor model V / V_batt)."""
    af, params = vehicle
    lo = simulate(params, af, _hover_thrust_scenario(af, firmware_battery_v=20.0))
    hi = simulate(params, af, _hover_thrust_scenario(af, firmware_battery_v=24.0))
    ratio = float(lo.raw[lo.armed][5, 0] / hi.raw[hi.armed][5, 0])
    assert ratio == pytest.approx(24.0 / 20.0, rel=1e-6)


def test_scenario_file_reads_the_environment() -> None:
    s = loads_scenario("name: x\nfield_altitude_m: 1387\nfirmware_battery_v: 23.0\n", "x.yaml")
    assert s.field_altitude_m == 1387.0 and s.firmware_battery_v == 23.0
    assert s.firmware_air_density is None
    with pytest.raises(ScenarioError) as err:
        loads_scenario("name: x\nfield_altitude_m: 1387\nfirmware_air_density: 1.07\n", "y.yaml")
    msg = str(err.value)
    assert msg.startswith("y.yaml:2: field_altitude_m:") and "not both" in msg and "\n" not in msg
    with pytest.raises(ScenarioError) as err:
        loads_scenario("name: x\nfirmware_battery_v: -3\n", "z.yaml")
    assert str(err.value).startswith("z.yaml:2: firmware_battery_v: expected a positive number")


def test_cli_flags(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--field-altitude-m``, ``--air-density``, ``--battery-v``; both densities: exit 2."""
    af_path = tmp_path / "rs.yaml"
    assert main(["convert", str(DATA), "-o", str(af_path), "--to", "flightmix"]) == 0
    params = tmp_path / "rs.params.yaml"
    assert main(["design", str(af_path), "-o", str(params), "--set", "FAILSAFE_THR=0.3"]) == 0
    capsys.readouterr()
    code = main([
        "sim", str(params), "--airframe", str(af_path), "--duration", "3",
        "--field-altitude-m", "1387", "--battery-v", "23.0", "--json",
    ])  # fmt: skip
    out = capsys.readouterr().out
    assert code == 0, out
    assert '"verdict": "flew"' in out
    code = main([
        "sim", str(params), "--airframe", str(af_path), "--field-altitude-m", "1387",
        "--air-density", "1.07",
    ])  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert "--field-altitude-m, --air-density" in err[0] and "not both" in err[0]
    assert load_airframe(af_path).gravity_m_s2 == rs.ROSFLIGHT_SIM_GRAVITY

"""Torque authority at hover: against closed forms for the canned mixers, fixed wings, airframes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flightmix import Mixer, canned_mixer
from flightmix.analysis._authority import (
    PLANES,
    SATURATION_FACTOR,
    authority,
    hover_command,
    vehicle_of_mixer,
)
from flightmix.firmware._canned import CANNED_NAMES, LAYOUTS
from flightmix.model._airframe import Airframe
from flightmix.model._vehicle import vehicle_of_airframe
from flightmix.plot._source import airframe_source, canned_params, canned_source

MULTIROTOR_IDS = sorted(LAYOUTS)
IDLE = 0.1  # MOTOR_IDLE_THR default; ARM_SPIN_MOTORS default 1: motors never go below it


def closed_form_limits(mixer_id: int, dirs: np.ndarray, hover: float) -> np.ndarray:
    """Largest s with every motor in [idle, 1] for hover + s * dir: the exact-delivery limit of
    a canned multirotor (its effectiveness has full row rank in Fz, Qx, Qy, Qz)."""
    t = canned_mixer(mixer_id)
    motors = [i for i, o in enumerate(t.output_types) if o.label == "motor"]
    m = t.matrix.astype(np.float64)
    h = m[2, motors] * hover  # (n,)
    g = dirs @ m[3:6, motors]  # (K, n): output change per unit torque
    with np.errstate(divide="ignore", invalid="ignore"):
        room = np.where(g > 0, (1.0 - h) / g, np.where(g < 0, (IDLE - h) / g, np.inf))
    return np.asarray(room.min(axis=1))


@pytest.mark.parametrize("mixer_id", MULTIROTOR_IDS, ids=[CANNED_NAMES[i] for i in MULTIROTOR_IDS])
def test_canned_limits_match_closed_form(mixer_id: int) -> None:
    mixer = Mixer(canned_params(mixer_id))
    a = authority(mixer, vehicle_of_mixer(mixer), directions=36)
    assert a.feasible
    assert a.hover == pytest.approx(-0.5, abs=2e-4)  # quirk 6: hex and Y6 Fz gain 0.9998
    for plane in a.planes:
        i, j = plane.axes
        dirs = np.zeros((len(plane.angles), 3))
        dirs[:, i] = np.cos(plane.angles)
        dirs[:, j] = np.sin(plane.angles)
        expected = closed_form_limits(mixer_id, dirs, a.hover)
        assert plane.limit == pytest.approx(expected, rel=1e-4, abs=1e-5)
        assert plane.boundary == pytest.approx(plane.limit[:, None] * dirs[:, [i, j]])


def test_quad_x_numbers_and_saturation() -> None:
    src = canned_source("quad_x")
    a = src.authority(directions=8)
    # motors 0.5 +- 0.35355 per unit roll: idle (0.1) binds first, 0.4 / 0.35355
    assert a.axis_limits[0] == pytest.approx([0.4 / 0.353553, 0.4 / 0.353553], rel=1e-4)
    assert a.axis_limits[2] == pytest.approx([1.6, 1.6], rel=1e-4)  # 0.4 / 0.25
    roll_pitch = a.planes[PLANES.index((0, 1))]
    # asked for twice the roll limit: M3, M4 scaled to 1, M1, M2 clamped at idle
    assert roll_pitch.saturated[0] == pytest.approx([0.7071 * (2 * 1.0 - 2 * IDLE), 0.0], abs=1e-4)
    assert roll_pitch.saturated_thrust[0] == pytest.approx(-0.25 * (2 * 1.0 + 2 * IDLE), abs=1e-5)
    assert SATURATION_FACTOR == 2.0
    assert a.torque_units == "normalised"


def test_limit_is_where_the_firmware_stops_delivering() -> None:
    mixer = Mixer(canned_params("hex_x"))
    vehicle = vehicle_of_mixer(mixer)
    a = authority(mixer, vehicle, directions=12)
    plane = a.planes[0]
    for scale, delivered in ((0.999, True), (1.01, False)):
        cmd = np.zeros((len(plane.angles), 6))
        cmd[:, 2] = a.hover
        cmd[:, 3:5] = scale * plane.boundary
        wrench = vehicle.wrench(mixer.mix_batch(cmd, override="both").raw)
        err = np.abs(wrench[:, 2:5] - cmd[:, 2:5]).max(axis=1)
        assert bool((err < 1e-4).all()) is delivered


def test_fixed_wing_servo_boxes() -> None:
    fw = canned_source("fixedwing").authority(directions=8)
    assert fw.throttle_axis == 0 and fw.hover == pytest.approx(0.5)
    assert fw.axis_limits == pytest.approx(np.ones((3, 2)), rel=1e-4)
    vt = canned_source("vtail").authority(directions=8)
    assert vt.axis_limits == pytest.approx(np.array([[1, 1], [2, 2], [2, 2]]), rel=1e-4)
    pitch_yaw = vt.planes[PLANES.index((1, 2))]
    # |Qy| + |Qz| <= 2 (each ruddervator is +-0.5 Qy + 0.5 Qz, clamped to +-1): sqrt(2) at 45
    assert pitch_yaw.limit[1] == pytest.approx(math.sqrt(2), rel=1e-4)


def test_esc_calibration_has_no_attitude_authority() -> None:
    a = canned_source("esc_calibration").authority(directions=8)
    assert a.hover == pytest.approx(0.5)  # +Fz on every output (quirk 5)
    assert not a.axis_limits.any()


def test_hover_command() -> None:
    assert hover_command(Mixer(canned_params("quad_x"))) == -0.5
    assert hover_command(Mixer(canned_params("fixedwing"))) == 0.5
    assert hover_command(Mixer({})) == 0.0  # invalid primary: no motors


def quad(mass_kg: float) -> Airframe:
    a = 0.2
    return Airframe.from_lists(
        [[a, a, 0], [-a, a, 0], [-a, -a, 0], [a, -a, 0]],
        ["CCW", "CW", "CCW", "CW"],
        mass_kg=mass_kg,
        battery_max_v=16.8,
    )


def test_airframe_hover_at_weight_in_newton_metres() -> None:
    af = quad(2.0)
    src = airframe_source(af)
    assert src.mixer is not None and src.vehicle is not None
    a = src.authority(directions=16)
    assert a.hover == pytest.approx(-2.0 * 9.80665)
    assert a.torque_units == "N m" and a.feasible
    assert "2 kg" in a.hover_note
    # symmetric quad: +- roll equal, +- pitch equal, roll = pitch
    assert a.axis_limits[0, 0] == pytest.approx(a.axis_limits[0, 1], rel=1e-3)
    assert a.axis_limits[0, 0] == pytest.approx(a.axis_limits[1, 0], rel=1e-3)
    # at 99 % of the +roll limit the firmware mixer delivers it through the airframe's physics
    vehicle = vehicle_of_airframe(af)
    cmd = np.array([[0, 0, a.hover, 0.99 * a.axis_limits[0, 1], 0, 0]])
    raw = src.mixer.mix_batch(cmd, override="both", battery_voltage=af.battery_max_v).raw
    assert vehicle.wrench(raw)[0, 2:6] == pytest.approx(cmd[0, 2:6], rel=1e-4, abs=1e-4)


def test_airframe_too_heavy_to_hover() -> None:
    a = airframe_source(quad(500.0)).authority(directions=8)
    assert not a.feasible
    assert not a.axis_limits.any()


def test_quad_x_roll_limit_by_hand() -> None:
    """Reference section 2: quad X's stored table, pseudo-inverted; section 4: motors clamped to
    [MOTOR_IDLE_THR, 1] when armed, scaled by 1 / max |motor| above 1. At Fz = -0.5 every
    motor sits at 0.5 and each unit of roll moves it by 1 / (4 * 0.7071): the idle floor is
    reached first, at 0.4 / 0.35356 = 1.1314 (normalised torque of the stored table)."""
    table = np.zeros((6, 4))
    table[2] = -0.25
    table[3] = [-0.7071, -0.7071, 0.7071, 0.7071]
    table[4] = [0.7071, -0.7071, -0.7071, 0.7071]
    table[5] = [1, -1, 1, -1]
    applied = np.linalg.pinv(table).T  # input x output
    motors_at_hover = applied[2] * -0.5
    assert motors_at_hover == pytest.approx([0.5] * 4)
    per_roll = np.abs(applied[3])
    assert per_roll == pytest.approx([1 / (4 * 0.7071)] * 4)
    by_hand = (0.5 - IDLE) / per_roll[0]  # 1.1314; full throttle only at 0.5 / 0.35356 = 1.414
    assert by_hand == pytest.approx(0.4 * 4 * 0.7071) == pytest.approx(1.13136, abs=1e-5)
    mixer = Mixer(canned_params("quad_x"))
    a = authority(mixer, vehicle_of_mixer(mixer), directions=8)
    assert a.hover == -0.5
    for got in (*a.axis_limits[0], *a.axis_limits[1]):  # roll and pitch, both ways
        assert by_hand <= got <= by_hand * (1 + 5e-5)  # generous by the tolerance, no more
    assert a.axis_limits[2] == pytest.approx([(0.5 - IDLE) / 0.25] * 2, rel=5e-5)
    # without the idle floor (ARM_SPIN_MOTORS = 0) the motors may go down to 0
    free = Mixer(canned_params("quad_x").updated({"ARM_SPIN_MOTORS": 0}))
    b = authority(free, vehicle_of_mixer(free), directions=8)
    assert b.axis_limits[0] == pytest.approx([0.5 / per_roll[0]] * 2, rel=5e-5)

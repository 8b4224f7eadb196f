"""The rotor model behind a PX4 parameter file (:mod:`flightmix.formats._px4`): PX4 holds only
each rotor's thrust at full command (``CA_ROTORn_CT``, N) and torque/thrust (``CA_ROTORn_KM``,
m). Reading takes the motor, propeller and battery from the comment line flightmix writes when
they give the file's CT and KM, else invents them so that they do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from flightmix.model import DEFAULT_AIR_DENSITY, Motor, Propeller, RotorModel

__all__ = [
    "INVENTED_BATTERY_V",
    "MODEL_KEYS",
    "MODEL_TAG",
    "RotorModelRead",
    "full_thrust",
    "rotor_model",
]

#: The comment line flightmix writes with the rotor model the CT values were computed from.
MODEL_TAG = "# flightmix rotor model:"
MODEL_KEYS = (
    "PROP_DIAMETER", "PROP_CT", "PROP_CQ", "MOTOR_RESISTANCE", "MOTOR_KV", "NO_LOAD_CURRENT",
    "BATT_VOLT_MAX", "air_density", "mass_kg", "surface_torque_scale",
)  # fmt: skip
#: Relative agreement of the commented rotor model with the file's CT and KM (float32 values).
_MODEL_AGREEMENT = 1e-6
#: Battery voltage (V) invented when neither the file's comment nor ``--battery-v`` gives one.
INVENTED_BATTERY_V = 25.0


@dataclass(frozen=True)
class RotorModelRead:
    """The motor, propeller(s), battery and air the read-back airframe gets."""

    propeller: Propeller
    motor: Motor
    battery_v: float
    air_density: float
    per_rotor: tuple[Propeller, ...] = ()
    mass_kg: float | None = None
    surface_scale: float | None = None


def _comment_model(text: str) -> dict[str, float] | None:
    """The values of flightmix's rotor-model comment line, or ``None`` (absent or garbled)."""
    for raw in text.splitlines():
        line = raw.strip()
        if not line.startswith(MODEL_TAG):
            continue
        values: dict[str, float] = {}
        for item in line[len(MODEL_TAG) :].split():
            key, _, value = item.partition("=")
            try:
                values[key] = float(value)
            except ValueError:
                return None
        need = MODEL_KEYS[:8]
        if all(k in values and math.isfinite(values[k]) for k in need):
            return values
        return None
    return None


def full_thrust(prop: Propeller, motor: Motor, rho: float, volts: float) -> float:
    """Thrust (N) of one rotor at full command: ``kT Omega_max^2`` at ``volts``
    (flightmix's rotor model, :mod:`flightmix.model._motor`): PX4's ``CA_ROTORn_CT``."""
    omega = RotorModel.of(prop, motor, rho).omega(volts)
    return prop.thrust_gain(rho) * omega * omega


def _close(a: float, b: float) -> bool:
    return abs(a - b) <= _MODEL_AGREEMENT * max(abs(a), abs(b))


def rotor_model(
    text: str, cts: list[float], kms: list[float], battery_v: float | None, lost: list[str]
) -> RotorModelRead:
    """Motor, propeller and battery keeping every rotor's CT (thrust at full command, N) and
    |KM| (torque/thrust, m): flightmix's own figures from its comment line when they give the
    file's CT and KM, else invented ones (the firmware-default motor and propeller diameter,
    C_T and C_Q solved for)."""
    values = _comment_model(text)
    if values is not None:
        prop, motor = RotorModel.from_params(values).parts()
        volts = values["BATT_VOLT_MAX"] if battery_v is None else battery_v
        rho = values["air_density"]
        try:
            ct = full_thrust(prop, motor, rho, volts)
            km = prop.cq * prop.diameter_m / prop.ct
        except (ValueError, ZeroDivisionError, OverflowError):
            ct = km = math.nan
        if all(_close(ct, c) for c in cts) and all(_close(km, abs(k)) for k in kms):
            if battery_v is None:
                lost.append(
                    "motor, propeller, battery and air density: PX4 holds only CT and KM; "
                    f"taken from flightmix's comment line in the file (they give CT = {ct:.6g} N "
                    f"and |KM| = {km:.6g} m); battery {volts:g} V"
                )
            mass = values.get("mass_kg")
            scale = values.get("surface_torque_scale")
            return RotorModelRead(prop, motor, volts, rho, mass_kg=mass, surface_scale=scale)
        lost.append(
            "flightmix's rotor-model comment does not give the file's CA_ROTORn_CT/KM (the "
            "parameters were edited, or --battery-v differs): ignored"
        )
    volts = INVENTED_BATTERY_V if battery_v is None else battery_v
    if battery_v is None:
        lost.append(
            f"battery: PX4 does not hold it; invented {volts:g} V; give the real one with "
            "--battery-v"
        )
    rho = DEFAULT_AIR_DENSITY
    base_prop, default_motor = Propeller.firmware_default(), Motor.firmware_default()
    motor = _motor_for(default_motor, volts, max(cts), max(abs(k) for k in kms))
    lowered = (
        "" if motor == default_motor else ", R lowered so that the motor can give the largest CT"
    )
    props = [_propeller_for(ct, abs(km), base_prop.diameter_m, motor, rho, volts)
             for ct, km in zip(cts, kms, strict=True)]  # fmt: skip
    same = all(p == props[0] for p in props)
    lost.append(
        "motor and propeller: PX4 holds only thrust at full command (CT) and torque/thrust (KM); "
        f"invented: motor R = {motor.resistance_ohm:.6g} ohm, K_V = {motor.kv_v_s_per_rad:.6g} "
        f"V s/rad, i0 = {motor.no_load_current_a:.6g} A and propeller diameter "
        f"{base_prop.diameter_m:.6g} m (the firmware defaults{lowered}), air {rho:g} kg/m^3; "
        "C_T and "
        "C_Q chosen so that every rotor keeps its CT and KM (the throttle-fraction mixer is "
        "kept; the physical mixer's Omega^2 scale follows from the invented figures)"
    )
    if same:
        return RotorModelRead(props[0], motor, volts, rho)
    lost.append("rotors' different CT or |KM|: one propeller per rotor (the board holds one)")
    return RotorModelRead(props[0], motor, volts, rho, per_rotor=tuple(props))


def _motor_for(motor: Motor, volts: float, ct: float, km: float) -> Motor:
    """``motor``, its resistance lowered (halved until) so that it can give thrust ``ct`` (N)
    at ``volts`` with |KM| = ``km``: the thrust at full command is below ``V K_V / (KM R)``."""
    while motor.resistance_ohm > 0.0 and (
        volts * motor.kv_v_s_per_rad / (km * motor.resistance_ohm) < 4.0 * ct
        or motor.resistance_ohm * motor.no_load_current_a > 0.5 * volts
    ):
        motor = replace(motor, resistance_ohm=motor.resistance_ohm / 2.0)
    return motor


def _propeller_for(
    ct: float, km: float, diameter_m: float, motor: Motor, rho: float, volts: float
) -> Propeller:
    """The propeller of ``diameter_m`` whose C_T and C_Q = km C_T / D give thrust ``ct`` (N) at
    full command with ``motor`` at ``volts``; the thrust at full command grows with C_T, so
    bisection (on log C_T, to float64 precision)."""

    def thrust(c: float) -> float:
        return full_thrust(Propeller(diameter_m, c, km * c / diameter_m), motor, rho, volts)

    lo, hi = 1e-9, 1e3
    while thrust(hi) < ct:  # pragma: no cover - _motor_for leaves headroom
        hi *= 10.0
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        if thrust(mid) < ct:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-15 * hi:
            break
    c = hi if abs(thrust(hi) - ct) <= abs(thrust(lo) - ct) else lo
    return Propeller(diameter_m, c, km * c / diameter_m)

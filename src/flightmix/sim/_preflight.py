"""Before flying: does the scenario fit the vehicle, can the rotors lift it, and does ``check``
find an error in the parameter set on this airframe (pure functions, no I/O).

``flightmix sim`` refuses a flight whose preflight has errors (exit 2) unless told
``--no-check``; a vehicle whose rotors cannot lift its weight is ``did-not-take-off`` without
flying, with the thrust figures.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from flightmix.check import Finding, Severity, check_params
from flightmix.design import GRAVITY, Airframe
from flightmix.errors import ScenarioError
from flightmix.firmware import Mixer
from flightmix.model import Vehicle
from flightmix.model import _actuator_tables as tb
from flightmix.params import ParamSet
from flightmix.sim import _physics as ph
from flightmix.sim._scenario import BUILTIN, Scenario, builtin_scenario
from flightmix.sim._vehicle import battery_volts, sim_vehicle
from flightmix.sim._verdict import Criterion

#: A rotor whose thrust axis points up by more than this (its -z component) is a lift rotor.
LIFT_AXIS_Z = 0.5


def lift_rotors(airframe: Airframe) -> tuple[int, ...]:
    """Indices of the airframe's lift rotors (thrust axis mostly up, -z in NED)."""
    return tuple(i for i, r in enumerate(airframe.rotors) if -r.axis[2] > LIFT_AXIS_Z)


def vehicle_class(airframe: Airframe) -> str:
    """``multirotor`` (lift rotors, a quadplane too), ``fixed-wing`` (no lift rotors, and an
    aero block or control surfaces) or ``other``."""
    if lift_rotors(airframe):
        return "multirotor"
    return "fixed-wing" if airframe.aero is not None or airframe.surfaces else "other"


def scenarios_for(kind: str) -> tuple[str, ...]:
    """The built-in scenarios a vehicle of class ``kind`` can fly."""
    return tuple(name for name in BUILTIN if builtin_scenario(name).vehicle in ("any", kind))


def check_scenario_fits(scenario: Scenario, airframe: Airframe) -> None:
    """Raise :class:`ScenarioError` (exit 2) when ``scenario`` is for another kind of vehicle,
    naming the built-in scenarios that fit."""
    kind = vehicle_class(airframe)
    if scenario.vehicle in ("any", kind):
        return
    fits = scenarios_for(kind)
    what = {
        "multirotor": "has lift rotors (a multirotor)",
        "fixed-wing": "has no lift rotors (a fixed wing)",
        "other": "has neither lift rotors nor control surfaces",
    }[kind]
    need = (
        "lift rotors (rotors whose thrust points up)"
        if scenario.vehicle == "multirotor"
        else "a fixed wing (control surfaces and no lift rotors)"
    )
    raise ScenarioError(
        f"scenario {scenario.name!r} needs {need}, and the airframe {airframe.name!r} {what}; "
        f"scenarios that fit: {', '.join(fits) if fits else 'none built in'}"
    )


def lift_criterion(vehicle: Vehicle, mass_kg: float) -> Criterion:
    """The largest upward thrust (N) of the lift rotors at full throttle on a full battery,
    against the weight (N): ``passed`` when it can lift it."""
    volts = battery_volts(vehicle)
    total = 0.0
    for j in range(vehicle.n_rotors):
        w = ph.steady_omega(vehicle.rotors, j, volts)
        total += vehicle.rotors[j, tb.R_KT] * w * w * -vehicle.rotors[j, tb.R_AXIS + 2]
    weight = mass_kg * GRAVITY
    return Criterion(
        f"upward thrust at full throttle ({volts:g} V) against the weight "
        f"{weight:.4g} N ({mass_kg:g} kg)",
        float(total),
        weight,
        "N",
        bool(total > weight),
        at_least=True,
        fails_as="did-not-take-off",
    )


@dataclass(frozen=True)
class Preflight:
    """What the preflight found: ``errors`` (check findings at error level, which refuse the
    flight), ``warnings`` (check warnings, passed on) and ``lift`` (``None`` for a vehicle
    without lift rotors)."""

    errors: tuple[Finding, ...]
    warnings: tuple[Finding, ...]
    lift: Criterion | None


def preflight(
    params: ParamSet | Mapping[str, object],
    airframe: Airframe,
    scenario: Scenario,
    *,
    mixer: Mixer | None = None,
) -> Preflight:
    """Check ``params`` on ``airframe`` for ``scenario`` (``mixer``: the firmware-equivalent
    mixer already built from ``params``, used instead of building another).

    Raises
    ------
    ScenarioError
        The scenario is for another kind of vehicle (:func:`check_scenario_fits`).
    """
    check_scenario_fits(scenario, airframe)
    findings = check_params(params, airframe=airframe, mixer=mixer)
    lift = None
    if lift_rotors(airframe) and scenario.vehicle == "multirotor":
        lift = lift_criterion(sim_vehicle(airframe), airframe.mass_kg)
    errors = tuple(
        f
        for f in findings
        if f.severity == Severity.ERROR
        and not (lift is not None and not lift.passed and f.rule == "hover-impossible")
    )
    warnings = tuple(f for f in findings if f.severity == Severity.WARNING)
    return Preflight(errors, warnings, lift)

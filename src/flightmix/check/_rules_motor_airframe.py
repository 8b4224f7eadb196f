"""The rule comparing the board's motor and propeller parameters with an airframe file's
(``motor-params-airframe``): with USE_MOTOR_PARAM = 1 the firmware turns every motor output into
a throttle with its one shared MOTOR_*/PROP_* model."""

from __future__ import annotations

import math
from collections.abc import Iterator

from flightmix.check._airframes import ExpectedAirframe
from flightmix.check._context import Context
from flightmix.check._findings import Finding, make
from flightmix.model import Airframe, RotorModel
from flightmix.params import mixer_param

__all__ = ["PARAM_TOLERANCE", "motor_params_airframe"]

#: Relative difference above which a motor or propeller parameter differs from the airframe's.
PARAM_TOLERANCE = 0.01


def motor_params_airframe(ctx: Context) -> Iterator[Finding]:
    """``motor-params-airframe``: board motor and propeller parameters vs the airframe file."""
    air = ctx.airframe
    if air is None or air.airframe is None or not ctx.use_motor_param or ctx.mixer is None:
        return
    model = air.airframe
    wanted = RotorModel.of(model.propeller, model.motor, model.air_density).to_params()
    # MOTOR_KV first: the most common slip (rpm/V for V s/rad) leads the message.
    pairs = {"MOTOR_KV": wanted.pop("MOTOR_KV"), **wanted, "BATT_VOLT_MAX": model.battery_max_v}
    yield from _own_rotor_models(ctx, air, model)
    differ = []
    for name, want in pairs.items():
        have = ctx.value(name)
        if abs(have - want) > PARAM_TOLERANCE * max(abs(want), 1e-9):
            differ.append((name, have, want))
    if not differ:
        return
    shown = ", ".join(f"{n} = {h:.4g} (airframe {w:.4g})" for n, h, w in differ)
    yield make(
        "motor-params-airframe",
        f"USE_MOTOR_PARAM = 1 computes throttle from the board's motor parameters, and they "
        f"differ from the airframe {air.name}'s: {shown}",
        "set them to the airframe's values",
        [n for n, _, _ in differ],
        lines=ctx.lines,
    )


def _own_rotor_models(ctx: Context, air: ExpectedAirframe, model: Airframe) -> Iterator[Finding]:
    """Rotors with their own motor or propeller: USE_MOTOR_PARAM = 1 converts every motor
    output with the one shared model, so their speed (and thrust) is not what the mixer asks."""
    rho, volts = model.air_density, model.battery_max_v
    shared = RotorModel.of(model.propeller, model.motor, rho).omega(volts)
    for i, rotor in enumerate(model.rotors):
        prop, motor = model.rotor_propeller(i), model.rotor_motor(i)
        own = [
            what
            for what, mine, common in (
                ("motor", motor, model.motor),
                ("propeller", prop, model.propeller),
            )
            if not _same_model(mine, common)
        ]
        if not own:
            continue
        a = air.actuator_at(rotor.output)
        label = a.label if a is not None else f"rotor {i + 1}"
        speed = RotorModel.of(prop, motor, rho).omega(volts)
        ratio = (speed / shared) ** 2 if shared > 0 else math.inf
        yield make(
            "motor-params-airframe",
            f"the airframe's {label} on output {rotor.output} has its own "
            f"{' and '.join(own)}, but USE_MOTOR_PARAM = 1 turns every motor output into a "
            "throttle with the one shared MOTOR_*/PROP_* model: at full throttle it turns at "
            f"{speed:.0f} rad/s where that model says {shared:.0f} rad/s, so it gives "
            f"{ratio:.2f} times the thrust the mixer asks of it",
            "design the mixer with --normalised (USE_MOTOR_PARAM = 0: the mixer accounts for "
            "each rotor's motor and propeller), or fit that rotor with the shared motor and "
            "propeller",
            ["USE_MOTOR_PARAM", *(mixer_param("PRI", r, rotor.output) for r in range(6))],
            lines=ctx.lines,
        )


def _same_model(a: object, b: object) -> bool:
    """Two motors or propellers equal within :data:`PARAM_TOLERANCE` field by field."""
    if type(a) is not type(b):
        return False
    fields = getattr(a, "__dataclass_fields__", {})
    for name in fields:
        xs, ys = getattr(a, name), getattr(b, name)
        if xs is None or ys is None:  # optional fields (a propeller's polynomials)
            if xs is not ys:
                return False
            continue
        pairs = zip(xs, ys, strict=True) if isinstance(xs, tuple) else [(xs, ys)]
        for x, y in pairs:
            if abs(float(x) - float(y)) > PARAM_TOLERANCE * max(abs(float(y)), 1e-9):
                return False
    return True

"""A mixer declared to be for the rotors left after failures: ``flightmix check --airframe
FILE --failed I --give-up Qz`` (:func:`declare`).

The mixer is compared with the airframe without the failed rotors, and what the declaration
explains (a given-up axis's missing authority; the yaw row's signs of a degraded mixer, which are
not the rotors' spins) is information. Without a declaration nothing changes: a rotor whose
output the mixer does not drive is an error.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from flightmix.analysis import failed_airframe
from flightmix.check._airframes import ExpectedAirframe
from flightmix.check._findings import Finding
from flightmix.model import Airframe
from flightmix.params import ParamSet

if TYPE_CHECKING:  # pragma: no cover
    from flightmix.design import Design

__all__ = ["INVERSE_TOLERANCE", "Declared", "declare"]

#: ``effectiveness x mixer`` within this of the identity (on the axes kept) is an exact inverse
#: of the remaining rotors (float32 matrix entries are good to about 1e-7).
INVERSE_TOLERANCE = 1e-4


@dataclass(frozen=True, eq=False)
class Declared:
    """A mixer declared to be for the rotors left after failures (``flightmix check
    --airframe FILE --failed I --give-up Qz``), as :func:`declare` found it.

    Attributes
    ----------
    expected
        What the mixer is compared with: the airframe without the failed rotors (its gains:
        the file's own matrix when :attr:`exact`, else the design of the rotors left).
    failed, give_up
        As declared.
    exact
        The file's matrix is an exact inverse of the rotors left on the axes kept
        (``effectiveness x mixer`` within :data:`INVERSE_TOLERANCE` of the identity).
    yaw_imbalance
        With :attr:`exact`: ``|net drag torque| / total drag torque`` at hover through the
        firmware-equivalent mixer, with the airframe's own spins (``None`` if not computed).
    """

    expected: ExpectedAirframe
    failed: tuple[int, ...]
    give_up: tuple[str, ...]
    exact: bool = False
    yaw_imbalance: float | None = None

    def excuse(self, findings: Sequence[Finding]) -> list[Finding]:
        """``findings`` with what the declaration explains made information: the
        ``axis-no-authority`` of a given-up axis, and ``yaw-not-cancelled`` (which takes the
        rotors' spins from the signs of the yaw row, as a degraded mixer does not have them)
        when the airframe's own spins balance at hover within the rule's 5 %."""
        from flightmix.check._context import input_label
        from flightmix.check._findings import Severity, sort_findings
        from flightmix.check._rules_matrix import YAW_IMBALANCE
        from flightmix.model import WRENCH_AXES

        labels = {a: input_label(WRENCH_AXES.index(a)) for a in self.give_up}
        balanced = self.yaw_imbalance is not None and self.yaw_imbalance <= YAW_IMBALANCE
        out: list[Finding] = []
        for f in findings:
            axis = next((a for a, lab in labels.items() if f" {lab}:" in f.message), None)
            if f.rule == "axis-no-authority" and axis is not None:
                f = replace(
                    f,
                    severity=Severity.INFO,
                    message=f"{f.message} (declared: --give-up {axis}, the reduced-attitude "
                    "mixer lets yaw spin)",
                    fix="land as soon as possible; fly the full mixer once the rotor is repaired",
                )
            elif f.rule == "yaw-not-cancelled" and balanced and self.failed:
                f = replace(
                    f,
                    severity=Severity.INFO,
                    message=f"{f.message} (declared: --failed "
                    f"{','.join(map(str, self.failed))}; with the airframe's own spins the "
                    f"drag torques balance within {100 * (self.yaw_imbalance or 0.0):.2g} % at "
                    "hover: the yaw row's signs are not the spins of a degraded mixer)",
                    fix=None,
                )
            out.append(f)
        return sort_findings(out)


def declare(
    airframe: Airframe,
    params: ParamSet,
    *,
    failed: Sequence[int],
    give_up: Sequence[str] = (),
) -> Declared:
    """What ``flightmix check --airframe AIRFRAME --failed I [--give-up Qz]`` compares
    ``params`` with (:class:`Declared`).

    The airframe without the failed rotors (:func:`failed_airframe`: a failed rotor's output
    is expected undriven, AUX). Its gains are those of the remaining rotors' design, or the
    file's own matrix when that is an exact inverse of the remaining rotors on the axes kept
    (in the file's units): any mixer that delivers exactly what is asked of the rotors left
    (the pseudo-inverse, ``max-authority``, the reduced-attitude mixer of ``--give-up``)
    matches; a wrong one (a swapped output, a flipped sign, a failed output still driven, the
    intact mixer) does not, and the airframe rules say what is wrong with it.

    Raises
    ------
    AuthorityError
        An output without a rotor, an axis that cannot be given up, or no rotor left.
    """
    from flightmix.check._airframes import from_airframe
    from flightmix.design import design_mixer
    from flightmix.errors import FlightmixError
    from flightmix.model import WRENCH_AXES
    from flightmix.params import N_MIXER_OUTPUTS, mixer_param

    failed = tuple(sorted(set(failed)))
    give_up = tuple(dict.fromkeys(give_up))
    af = failed_airframe(airframe, failed, give_up)
    plain = Declared(from_airframe(af), failed, give_up)
    try:
        normalised = params.int_value("USE_MOTOR_PARAM") == 0
        base = design_mixer(af, normalised=normalised)
        outputs = af.outputs()
        m = np.array(
            [[params.float_value(mixer_param("PRI", a, o)) for a in range(6)] for o in outputs],
            dtype=np.float64,
        )
    except (FlightmixError, KeyError, ValueError):
        return plain
    kept = [WRENCH_AXES.index(a) for a in base.controllability.controlled if a not in give_up]
    w = base.normalised_effectiveness if normalised else base.effectiveness
    if not kept or not np.all(np.isfinite(m)):
        return plain
    error = float(np.abs(w[kept] @ m[:, kept] - np.eye(len(kept))).max())
    if not error <= INVERSE_TOLERANCE:
        return plain
    gains = np.zeros((6, N_MIXER_OUTPUTS), dtype=np.float64)
    for j, out in enumerate(outputs):
        gains[:, out] = m[j]
    expected = replace(plain.expected, gains=gains, gains_physical=gains)
    return Declared(expected, failed, give_up, True, _yaw_imbalance(base, params))


def _yaw_imbalance(base: Design, params: ParamSet) -> float | None:
    """``|net drag torque| / total drag torque`` of ``base``'s rotors (their own spins) at
    hover (``base``'s hover command) through the firmware-equivalent mixer of ``params``."""
    from flightmix.design._hover import wrench_of_outputs  # the pipeline's motor model
    from flightmix.errors import FlightmixError
    from flightmix.firmware import Mixer

    af = base.airframe
    if base.hover is None or not af.rotors:
        return None
    try:
        mixed = Mixer(params).mix(
            list(base.hover.command), battery_voltage=af.battery_max_v, rho=af.air_density
        )
    except FlightmixError:
        return None
    raw = [float(mixed.raw[o]) for o in af.outputs()]
    b = base.effectiveness
    _, omegas, _ = wrench_of_outputs(af, b, raw, af.battery_max_v)
    n = len(af.rotors)
    drag = b[5, :n] * np.square(np.array(omegas))
    total = float(np.abs(drag).sum())
    return abs(float(drag.sum())) / total if total > 0 else None

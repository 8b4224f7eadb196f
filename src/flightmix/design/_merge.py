"""The merge policy: a design written over a board's saved parameters (``--merge``).

:func:`merged_into` keeps every saved parameter the design does not set, and decides what to do
with the other mixer slot (the saved secondary under a primary design; the saved primary under a
secondary design), with warnings, or :class:`~flightmix.design.DesignError` where the result
cannot fly.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from flightmix.design._design import Design, DesignError
from flightmix.design._hover import FAILSAFE_OF_HOVER
from flightmix.firmware import (
    CANNED_NAMES,
    CUSTOM_MIXER_ID,
    NO_SECONDARY_ID,
    Mixer,
    OutputType,
    canned_mixer,
)
from flightmix.params import (
    N_INPUTS,
    N_MIXER_OUTPUTS,
    ParamSet,
    mixer_param,
    output_type_param,
    pwm_rate_param,
)

__all__ = ["merged_into"]


def merged_into(design: Design, saved: ParamSet) -> tuple[ParamSet, tuple[str, ...]]:
    """``saved`` (a board's saved parameters) with this design written over it.

    Every parameter the design does not set keeps its saved value. For a primary design the
    saved SECONDARY_MIXER is kept (with a warning) unless its units cannot work with this
    design's USE_MOTOR_PARAM, which applies to both mixers: a canned secondary under a
    physical design, or a custom secondary whose gains have the other form's size, is
    replaced by ``SECONDARY_MIXER = 255`` (offboard commands use this mixer), with a
    warning. For a secondary design the saved primary is checked: a canned primary must
    drive the same outputs (the firmware always uses the primary's header) and cannot be
    combined with ``USE_MOTOR_PARAM = 1`` (quirk 4); a custom primary must have gains of
    this design's form (else :class:`DesignError`), and its header is replaced by this
    design's, with a warning where it changes. An empty ``saved`` gets a warning.

    Returns
    -------
    (ParamSet, tuple of str)
        The merged set and the warnings about it.

    Raises
    ------
    DesignError
        The design cannot work with the saved parameters.
    """
    warnings: list[str] = []
    if len(saved) == 0:
        empty_file = f"{saved.source}: holds" if saved.source else "the saved set holds"
        warnings.append(
            f"{empty_file} no saved parameters: the result is the design alone, and "
            "loading it keeps every other value the board has (save the board's parameters "
            "with param_save_to_file to merge into them)"
        )
    if not design.secondary:
        ours, other = _over_saved_secondary(design, saved)
    else:
        ours, other = _under_saved_primary(design, saved)
    ours, failsafe = _failsafe_kept(design, ours, saved)
    merged = ours.merged_over(saved)
    warnings += [*other, *failsafe, *_failsafe_unset(design, merged, saved)]
    errors = Mixer(merged).init_errors
    if errors:
        where = saved.source or "saved parameters"
        raise DesignError(f"{where}: after merging: {'; '.join(errors)}")
    return merged, tuple(warnings)


def _form_and_use_motor_param(design: Design) -> tuple[str, int]:
    """The design's gain form (``"normalised"`` or ``"physical"``) and its USE_MOTOR_PARAM."""
    return ("normalised", 0) if design.normalised else ("physical", 1)


def _over_saved_secondary(design: Design, saved: ParamSet) -> tuple[ParamSet, list[str]]:
    """A primary design's parameters with the saved SECONDARY_MIXER kept or replaced (by
    :data:`~flightmix.firmware.NO_SECONDARY_ID` where its units cannot work with the
    design's), and the warnings about it."""
    ours = design.params
    warnings: list[str] = []
    if "SECONDARY_MIXER" not in saved:
        return ours, warnings
    form, use_mp = _form_and_use_motor_param(design)
    ours = _without(ours, {"SECONDARY_MIXER"})
    sec = saved.int_value("SECONDARY_MIXER")
    if 0 <= sec < CUSTOM_MIXER_ID and not design.normalised:
        # A canned mixer is in throttle units; USE_MOTOR_PARAM = 1 (this design)
        # reads its outputs as Omega^2, so offboard control would drop the vehicle.
        ours = ours.updated({"SECONDARY_MIXER": NO_SECONDARY_ID})
        warnings.append(
            f"{saved.where('SECONDARY_MIXER')} = {sec} ({CANNED_NAMES[sec]}) is "
            f"replaced by SECONDARY_MIXER = {NO_SECONDARY_ID}: a canned mixer is in "
            "throttle units, and with this design's USE_MOTOR_PARAM = 1 the "
            "firmware would read its outputs as Omega^2 whenever offboard control "
            "is active (the motors barely turn); offboard commands now use this "
            "mixer; design a secondary with `flightmix design --secondary` if you "
            "need another"
        )
    elif 0 <= sec < CUSTOM_MIXER_ID:
        warnings.append(
            f"{saved.where('SECONDARY_MIXER')} = {sec} is kept ({CANNED_NAMES[sec]}): "
            "the firmware uses the secondary's rows whenever no RC override is "
            "active; set SECONDARY_MIXER = 255 to use this mixer throughout"
        )
    elif sec == CUSTOM_MIXER_ID:
        outputs = [r.output for r in design.airframe.rotors]
        found = _form_of(design, saved, "SEC", outputs)
        if found is not None and found != form:
            ours = ours.updated({"SECONDARY_MIXER": NO_SECONDARY_ID})
            warnings.append(
                f"{saved.where('SECONDARY_MIXER')} = 11 is replaced by "
                f"SECONDARY_MIXER = {NO_SECONDARY_ID}: the saved custom secondary "
                f"(SEC_MIXER_a_b) has {_FORM_SIZE[found]} gains, but this design "
                f"sets USE_MOTOR_PARAM = {use_mp}, which applies to both mixers; "
                "offboard commands now use this mixer; design a secondary with "
                "`flightmix design --secondary"
                + (" --normalised" if design.normalised else "")
                + "` if you need another"
            )
        else:
            warnings.append(
                f"{saved.where('SECONDARY_MIXER')} = 11 is kept: the custom "
                "secondary (SEC_MIXER_a_b) must use the same units as this design "
                f"(USE_MOTOR_PARAM = {use_mp}) and drive the same outputs"
            )
    return ours, warnings


def _under_saved_primary(design: Design, saved: ParamSet) -> tuple[ParamSet, list[str]]:
    """A secondary design's parameters checked against the saved primary, and the warnings.

    Raises
    ------
    DesignError
        The saved primary cannot be combined with the design.
    """
    pri = saved.int_value("PRIMARY_MIXER")
    if 0 <= pri < CUSTOM_MIXER_ID:
        return _under_canned_primary(design, saved, pri), []
    if pri == CUSTOM_MIXER_ID:
        return _under_custom_primary(design, saved)
    invalid = (
        f"{saved.where('PRIMARY_MIXER')} = {pri}: not a valid mixer: the board "
        "will not arm (the secondary is only used beside a valid primary)"
    )
    return design.params, [invalid]


def _under_canned_primary(design: Design, saved: ParamSet, pri: int) -> ParamSet:
    """A secondary design's parameters under the saved canned primary ``pri``.

    Raises
    ------
    DesignError
        A physical design, or an output the canned header drives as another type.
    """
    if not design.normalised:
        raise DesignError(
            f"{saved.where('PRIMARY_MIXER')} is {pri} ({CANNED_NAMES[pri]}), a canned "
            "mixer: with USE_MOTOR_PARAM = 1 the firmware never loads the motor "
            "constants for it; design the secondary with --normalised, or "
            "design the primary as well"
        )
    header = canned_mixer(pri).output_types
    labels = dict(zip(design.airframe.outputs(), design.airframe.actuator_labels(), strict=True))
    for out, t in enumerate(design.table.output_types):
        if t != OutputType.AUX and header[out] != t:
            raise DesignError(
                f"{saved.where('PRIMARY_MIXER')} is {pri} ({CANNED_NAMES[pri]}) makes "
                f"out{out} {header[out].label}, but the secondary drives it as "
                f"{t.label} ({labels[out]}); the firmware always uses the primary's "
                "header"
            )
    # The firmware writes the canned header back itself.
    return _without(
        design.params,
        {output_type_param(i) for i in range(N_MIXER_OUTPUTS)}
        | {pwm_rate_param(i) for i in range(N_MIXER_OUTPUTS)},
    )


def _under_custom_primary(design: Design, saved: ParamSet) -> tuple[ParamSet, list[str]]:
    """A secondary design's parameters over the saved custom primary (whose gains must have
    the design's form), and the warnings about the header and USE_MOTOR_PARAM changing."""
    ours = design.params
    warnings: list[str] = []
    where = saved.source or "saved parameters"
    form, use_mp = _form_and_use_motor_param(design)
    primary_form = _check_custom_primary(design, saved, form, use_mp)
    changed = [
        name
        for i in range(N_MIXER_OUTPUTS)
        for name in (output_type_param(i), pwm_rate_param(i))
        if name in saved and saved[name] != ours[name]
    ]
    if changed:
        warnings.append(
            f"{where}: the header of the custom primary changes "
            f"({', '.join(changed)}): the firmware uses one header for both mixers; "
            "make sure the primary drives the same outputs"
        )
    if saved.int_value("USE_MOTOR_PARAM") != ours.int_value("USE_MOTOR_PARAM"):
        why = (
            "its matrix is empty"
            if primary_form is None
            else f"its gains are {_FORM_SIZE[primary_form]}, as this design's"
        )
        warnings.append(
            f"{saved.where('USE_MOTOR_PARAM')}: changes from "
            f"{saved.int_value('USE_MOTOR_PARAM')} to "
            f"{ours.int_value('USE_MOTOR_PARAM')}: it applies to the custom primary "
            f"too ({why})"
        )
    return ours, warnings


def _failsafe_kept(design: Design, ours: ParamSet, saved: ParamSet) -> tuple[ParamSet, list[str]]:
    """``ours`` without FAILSAFE_THR where the saved valid one stays, and the warning where it
    does not (under half the hover throttle of this vehicle)."""
    warnings: list[str] = []
    if "FAILSAFE_THR" in saved and 0.0 <= saved.float_value("FAILSAFE_THR") <= 1.0:
        kept, designed = saved.float_value("FAILSAFE_THR"), ours.float_value("FAILSAFE_THR")
        # The user's own valid failsafe throttle stays, unless on this vehicle it commands under
        # half the hover thrust on RC loss (flightmix check's failsafe-throttle-low): it was
        # chosen for another vehicle, and it would drop this one.
        hovers = design.hover is not None and design.hover.feasible
        if (
            hovers
            and ours.int_value("FIXED_WING") == 0
            and (kept < FAILSAFE_UNDER_HOVER * designed / FAILSAFE_OF_HOVER)
        ):
            warnings.append(
                f"{saved.where('FAILSAFE_THR')} = {kept:g} is under half this vehicle's hover "
                f"throttle {designed / FAILSAFE_OF_HOVER:.2f}: on RC loss it would fall; wrote "
                f"FAILSAFE_THR = {designed:g} (0.9 x hover) instead (--set FAILSAFE_THR=... to "
                "choose)"
            )
        else:
            ours = _without(ours, {"FAILSAFE_THR"})
    return ours, warnings


def _failsafe_unset(design: Design, merged: ParamSet, saved: ParamSet) -> list[str]:
    """The warning when the merged FAILSAFE_THR is outside 0..1 on the multirotor path."""
    warnings: list[str] = []
    failsafe = merged.float_value("FAILSAFE_THR")
    if merged.int_value("FIXED_WING") == 0 and not 0.0 <= failsafe <= 1.0:
        hover = design.hover
        hint = (
            f" (the hover throttle is {max(hover.raw):.3g})"
            if hover is not None and hover.raw
            else ""
        )
        held = (
            ""
            if "FAILSAFE_THR" in saved
            else "; the saved parameters do not hold it, so loading the file keeps the "
            "board's own value: check it, or add FAILSAFE_THR"
        )
        warnings.append(
            f"{saved.where('FAILSAFE_THR')} is {failsafe:g}: on the multirotor path "
            f"(FIXED_WING = 0) the board will not arm until it is set in 0..1{hint}{held}"
        )
    return warnings


def _form_of(
    design: Design, saved: ParamSet, prefix: Literal["PRI", "SEC"], outputs: Sequence[int]
) -> Literal["normalised", "physical"] | None:
    """Whether ``saved``'s ``prefix`` matrix has this design's normalised (throttle-sized)
    or physical (Omega^2-sized) motor gains, by the median |gain| of rows Fx..Qz over the
    motor ``outputs``; None for an empty matrix, or when the two sizes are too close."""
    n_r = len(design.airframe.rotors)
    if not n_r or not outputs:
        return None
    rotor_rows = design.mixer[:n_r]
    units = np.where(design.units > 0, design.units, 1.0)
    if design.normalised:
        norm = rotor_rows
        phys = design.full_scale[:n_r, None] * rotor_rows / units[None, :]
    else:
        phys = rotor_rows
        norm = rotor_rows * units[None, :] / design.full_scale[:n_r, None]
    typical = [_median_size(m.ravel()) for m in (norm, phys)]
    gains = [
        saved.float_value(mixer_param(prefix, a, b))
        for a in range(6)
        for b in outputs
        if 0 <= b < N_MIXER_OUTPUTS
    ]
    have = _median_size(np.array(gains, dtype=np.float64))
    small, big = typical
    if have is None or small is None or big is None or big < 16.0 * small:
        return None
    return "physical" if have > math.sqrt(small * big) else "normalised"


def _check_custom_primary(
    design: Design, saved: ParamSet, form: str, use_mp: int
) -> Literal["normalised", "physical"] | None:
    """A secondary design sets USE_MOTOR_PARAM for both mixers: the saved custom primary
    must be in the same units (else its gains are read in the other ones). Returns the
    primary's form, None for an empty matrix."""
    motors = [
        i
        for i in range(N_MIXER_OUTPUTS)
        if saved.int_value(output_type_param(i)) == int(OutputType.MOTOR)
    ] or [r.output for r in design.airframe.rotors]
    primary_form = _form_of(design, saved, "PRI", motors)
    if primary_form is None:
        empty = all(
            saved.float_value(mixer_param("PRI", a, b)) == 0.0
            for a in range(N_INPUTS)
            for b in range(N_MIXER_OUTPUTS)
        )
        if empty:
            return None
        primary_form = "physical" if saved.int_value("USE_MOTOR_PARAM") else "normalised"
    if primary_form == form:
        return primary_form
    effect = (
        "its throttle-sized gains would be read as Omega^2 and the motors barely turn"
        if use_mp
        else "its Omega^2 gains would be read as throttle and every motor saturates"
    )
    raise DesignError(
        f"{saved.where('PRIMARY_MIXER')} is 11: the saved custom primary (PRI_MIXER_a_b) "
        f"has {_FORM_SIZE[primary_form]} gains, but this secondary is designed with "
        f"USE_MOTOR_PARAM = {use_mp}, which applies to both mixers: {effect}; design the "
        "secondary "
        + ("with --normalised" if use_mp else "without --normalised")
        + ", or design the primary as well"
    )


#: What a normalised or physical mixer's motor gains look like, for messages.
#: A saved FAILSAFE_THR under this fraction of the vehicle's hover stick throttle is replaced
#: by the design's own (the threshold of flightmix check's ``failsafe-throttle-low``).
FAILSAFE_UNDER_HOVER = 0.5

_FORM_SIZE = {
    "normalised": "throttle-sized (normalised, USE_MOTOR_PARAM = 0)",
    "physical": "Omega^2-sized (physical, USE_MOTOR_PARAM = 1)",
}


def _median_size(values: NDArray[np.float64]) -> float | None:
    """The median |value| of the non-zero finite ``values``, or None."""
    v = np.abs(values[np.isfinite(values)])
    v = v[v > 0]
    return float(np.median(v)) if v.size else None


def _without(params: ParamSet, names: set[str]) -> ParamSet:
    """``params`` without ``names``."""
    return ParamSet(
        {k: v for k, v in params.data.items() if k not in names},
        {k: v for k, v in params.type_codes.items() if k not in names},
        params.source,
        {k: v for k, v in params.lines.items() if k not in names},
    )

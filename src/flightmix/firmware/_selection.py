"""What a board holds after a mixer is selected: PRIMARY_MIXER and the values it writes back.

On selecting a canned mixer the firmware writes the applied matrix and the header back into the
``PRI_MIXER_*`` (and ``SEC_MIXER_*``) parameters, overwriting any custom values stored there.
:func:`selection_params` gives that parameter set, ready to load with ``param_load_from_file``.
"""

from __future__ import annotations

from flightmix.firmware._canned import CUSTOM_MIXER_ID, FIXED_WING_IDS
from flightmix.firmware._tables import MixerTable
from flightmix.params import (
    N_INPUTS,
    N_MIXER_OUTPUTS,
    ParamSet,
    mixer_param,
    output_type_param,
    pwm_rate_param,
)

#: The id that marks "no secondary mixer" (any id >= 12 is invalid; this is the default).
NO_SECONDARY_ID = 255

#: The FAILSAFE_THR flightmix writes when the user gives none: the throttle a multirotor holds
#: after losing RC, in 0..1 so that the board can arm (the firmware default -1 cannot). 0.3 is
#: below the hover throttle of a typical multirotor (about 0.4..0.6), so the vehicle sinks
#: rather than climbs; set it a little below your vehicle's hover throttle
#: (``--set FAILSAFE_THR=...``).
DEFAULT_FAILSAFE_THROTTLE = 0.3


def selection_params(primary: MixerTable, secondary: MixerTable | None = None) -> ParamSet:
    """The mixer parameters of a board on which ``primary`` (and ``secondary``) are selected.

    Holds PRIMARY_MIXER, SECONDARY_MIXER (255 without a secondary), all 100 ``PRI_MIXER_a_b``
    and 100 ``SEC_MIXER_a_b`` entries (the secondary's applied matrix; without a secondary, the
    primary's, which is what the firmware then uses), the 20 header values, and FIXED_WING,
    RC_F_AXIS and USE_MOTOR_PARAM = 0 consistent with a canned primary (:func:`mode_params`).

    Parameters
    ----------
    primary
        The primary mixer table as applied (e.g. :func:`flightmix.canned_mixer`).
    secondary
        The secondary mixer table as applied (``canned_mixer(..., as_secondary=True)``).

    Examples
    --------
    >>> from flightmix import canned_mixer
    >>> p = selection_params(canned_mixer("quad_x"))
    >>> p["PRIMARY_MIXER"], p["SECONDARY_MIXER"], p["PRI_MIXER_2_0"], p["PRI_MIXER_OUT_0"]
    (2, 255, -1.0000001192092896, 2)
    """
    values: dict[str, object] = {
        "PRIMARY_MIXER": primary.id,
        "SECONDARY_MIXER": NO_SECONDARY_ID if secondary is None else secondary.id,
    }
    sec = primary if secondary is None else secondary
    for a in range(N_INPUTS):
        for b in range(N_MIXER_OUTPUTS):
            values[mixer_param("PRI", a, b)] = float(primary.matrix[a, b])
            values[mixer_param("SEC", a, b)] = float(sec.matrix[a, b])
    for i in range(N_MIXER_OUTPUTS):
        values[output_type_param(i)] = int(primary.output_types[i])
        values[pwm_rate_param(i)] = primary.pwm_rate_hz[i]
    values.update(mode_params(primary.id))
    if primary.id != CUSTOM_MIXER_ID:
        values["USE_MOTOR_PARAM"] = 0  # every canned table is in throttle units
    return ParamSet.from_mapping(values)


def mode_params(mixer_id: int) -> dict[str, int]:
    """FIXED_WING and RC_F_AXIS consistent with primary mixer ``mixer_id``.

    Fixed wings (9, 10): FIXED_WING = 1 and RC throttle on Fx (RC_F_AXIS = 0); multirotors:
    FIXED_WING = 0 and RC throttle on Fz (RC_F_AXIS = 2). A custom mixer (11) says nothing
    about its kind: nothing is returned for it.

    >>> mode_params(9), mode_params(2), mode_params(11)
    ({'FIXED_WING': 1, 'RC_F_AXIS': 0}, {'FIXED_WING': 0, 'RC_F_AXIS': 2}, {})
    """
    if mixer_id in FIXED_WING_IDS:
        return {"FIXED_WING": 1, "RC_F_AXIS": 0}
    if 0 <= mixer_id < 11:
        return {"FIXED_WING": 0, "RC_F_AXIS": 2}
    return {}

"""What a board holds after a mixer is selected: PRIMARY_MIXER and the values it writes back.

On selecting a canned mixer the firmware writes the applied matrix and the header back into the
``PRI_MIXER_*`` (and ``SEC_MIXER_*``) parameters, overwriting any custom values stored there.
:func:`selection_params` gives that parameter set, ready to load with ``param_load_from_file``.
"""

from __future__ import annotations

from flightmix.firmware.canned import FIXED_WING_IDS
from flightmix.firmware.schema import (
    N_INPUTS,
    N_MIXER_OUTPUTS,
    mixer_param,
    output_type_param,
    pwm_rate_param,
)
from flightmix.firmware.tables import MixerTable
from flightmix.params.paramset import ParamSet

#: The id that marks "no secondary mixer" (any id >= 12 is invalid; this is the default).
NO_SECONDARY_ID = 255


def selection_params(primary: MixerTable, secondary: MixerTable | None = None) -> ParamSet:
    """The mixer parameters of a board on which ``primary`` (and ``secondary``) are selected.

    Holds PRIMARY_MIXER, SECONDARY_MIXER (255 without a secondary), all 100 ``PRI_MIXER_a_b``
    and 100 ``SEC_MIXER_a_b`` entries (the secondary's applied matrix; without a secondary, the
    primary's, which is what the firmware then uses), the 20 header values, and FIXED_WING
    (1 for the fixed-wing mixers 9 and 10, else 0) with RC_F_AXIS = 0 for fixed wings (RC
    throttle on Fx), so that the set is consistent.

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
    (2, 255, -1.0, 2)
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
    fixed_wing = primary.id in FIXED_WING_IDS
    values["FIXED_WING"] = 1 if fixed_wing else 0
    if fixed_wing:
        values["RC_F_AXIS"] = 0
    return ParamSet.from_mapping(values)

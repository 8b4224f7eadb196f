"""The firmware-equivalent mixer: initialised from a parameter set, then one or many mixes.

:class:`Mixer` does what ``Mixer::init_mixing`` does with a parameter set (invalid primary ->
mixing disabled and an error; invalid secondary -> a copy of the primary; custom matrices loaded
as they are; canned tables pseudo-inverted) and then mixes commands exactly as
``Mixer::mix_output`` and the output stage do, in float32 (:mod:`flightmix.firmware.kernel`).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal, TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flightmix.errors import ArgumentTypeError, MixerError, ParamError, expect_type
from flightmix.firmware import kernel as k
from flightmix.firmware.canned import (
    CUSTOM_MIXER_ID,
    FIXED_WING_IDS,
    canned_mixer,
)
from flightmix.firmware.tables import MixerTable, OutputType
from flightmix.model.constants import DEFAULT_AIR_DENSITY, INPUT_LABELS, MIN_MOTOR_KV
from flightmix.model.motor import RotorModel
from flightmix.params.paramset import ParamSet
from flightmix.params.schema import (
    FLOAT32_MAX,
    N_INPUTS,
    N_MIXER_OUTPUTS,
    N_OUTPUTS,
    mixer_param,
    output_type_param,
    pwm_rate_param,
    short,
)

#: Names accepted for the RC override, with the firmware bitfield they stand for.
OVERRIDE_NAMES: Mapping[str, int] = {
    "none": 0x000,
    "attitude": 0x001,
    "throttle": 0x002,
    "both": 0x003,
}
#: The firmware warns when the largest motor output before scaling exceeds this.
OUTPUT_WARNING_LEVEL = 2.0

OverrideLike: TypeAlias = int | str
AuxLike: TypeAlias = (
    Sequence[tuple[str | OutputType, float] | None] | Mapping[int, tuple[str | OutputType, float]]
)
ParamsLike: TypeAlias = ParamSet | Mapping[str, object] | None


def parse_override(value: OverrideLike) -> int:
    """The RC override bitfield for ``value``: an int 0..1023 or none/attitude/throttle/both.

    >>> parse_override("attitude"), parse_override(0x222), parse_override("1023")
    (1, 546, 1023)
    """
    if isinstance(value, bool):
        raise MixerError(
            f"override: expected none, attitude, throttle, both or 0..1023, got {value}"
        )
    if isinstance(value, str):
        key = value.strip().lower()
        if key in OVERRIDE_NAMES:
            return OVERRIDE_NAMES[key]
        try:
            value = int(key, 0)
        except ValueError:
            raise MixerError(
                f"override: expected none, attitude, throttle, both or 0..1023, got {value!r}"
            ) from None
    if isinstance(value, float) and float(value).is_integer():
        value = int(value)
    if not isinstance(value, int | np.integer) or not 0 <= int(value) <= 0x3FF:
        raise MixerError(
            f"override: expected none, attitude, throttle, both or 0..1023, got {value!r}"
        )
    return int(value)


def parse_aux(aux: AuxLike | None) -> tuple[NDArray[np.int8], NDArray[np.float32]]:
    """Aux commands as (types (14,) int8, values (14,) float32) arrays.

    ``aux`` is a sequence of up to 14 ``(type, value)`` pairs (or ``None`` for "no command"),
    one per output channel, or a mapping channel -> ``(type, value)``. Types are ``aux``,
    ``servo`` or ``motor`` (or the firmware's ``AUX``, ``S``, ``M``).

    >>> t, v = parse_aux({4: ("servo", 0.3), 12: ("motor", 0.25)})
    >>> t[4], float(v[4]), t[12], t[0]
    (np.int8(1), 0.30000001192092896, np.int8(2), np.int8(0))
    """
    types = np.zeros(N_OUTPUTS, dtype=np.int8)
    values = np.zeros(N_OUTPUTS, dtype=np.float32)
    if aux is None:
        return types, values
    if isinstance(aux, Mapping):
        items = list(aux.items())
    elif isinstance(aux, str | bytes) or not isinstance(aux, Sequence):
        raise ArgumentTypeError(
            "aux: expected a sequence of (type, value) pairs or a mapping channel -> "
            f"(type, value), got {type(aux).__name__}"
        )
    else:
        if len(aux) > N_OUTPUTS:
            raise MixerError(f"aux: at most {N_OUTPUTS} commands (one per output), got {len(aux)}")
        items = [(i, a) for i, a in enumerate(aux) if a is not None]
    for channel, command in items:
        if isinstance(channel, bool) or not isinstance(channel, int | np.integer):
            raise MixerError(f"aux: channel must be an integer 0..13, got {channel!r}")
        if not 0 <= int(channel) < N_OUTPUTS:
            raise MixerError(f"aux: channel must be 0..13, got {channel}")
        try:
            kind, value = command
        except (TypeError, ValueError):
            raise MixerError(
                f"aux channel {channel}: expected a (type, value) pair, got {command!r}"
            ) from None
        try:
            t = kind if isinstance(kind, OutputType) else OutputType.parse(str(kind))
        except ValueError:
            raise MixerError(
                f"aux channel {channel}: type must be aux, servo or motor, got {kind!r}"
            ) from None
        if t == OutputType.GPIO:
            raise MixerError(f"aux channel {channel}: type must be aux, servo or motor, got gpio")
        try:
            x = float(value)
        except OverflowError:  # an integer past any float
            x = math.inf
        except (TypeError, ValueError):
            raise MixerError(
                f"aux channel {channel}: value must be a number, got {short(value)}"
            ) from None
        if not abs(x) <= FLOAT32_MAX:
            raise MixerError(
                f"aux channel {channel}: value must be a finite number that fits in float32, "
                f"got {short(value)}"
            )
        types[int(channel)] = int(t)
        values[int(channel)] = np.float32(x)
    return types, values


def custom_table(params: ParamSet, prefix: Literal["PRI", "SEC"] = "PRI") -> MixerTable:
    """The custom mixer (id 11) stored in ``params``: the matrix ``PRI_MIXER_a_b`` (or
    ``SEC_MIXER_a_b``) and the header ``PRI_MIXER_OUT_i`` / ``PRI_MIXER_PWM_i``; absent entries
    take the firmware defaults. (The firmware has no secondary header: a custom secondary
    contributes only its matrix, and the header always comes from the primary.)"""
    matrix = custom_matrix(params, prefix)
    return MixerTable("custom", CUSTOM_MIXER_ID, *_custom_header(params), matrix)


def custom_matrix(params: ParamSet, prefix: Literal["PRI", "SEC"] = "PRI") -> NDArray[np.float32]:
    """The 10x10 matrix (input x output) stored in ``PRI_MIXER_a_b`` or ``SEC_MIXER_a_b``."""
    return np.array(
        [
            [params.float_value(mixer_param(prefix, a, b)) for b in range(N_MIXER_OUTPUTS)]
            for a in range(N_INPUTS)
        ],
        dtype=np.float32,
    )


def _custom_header(params: ParamSet) -> tuple[tuple[OutputType, ...], tuple[float, ...]]:
    types = []
    for i in range(N_MIXER_OUTPUTS):
        name = output_type_param(i)
        code = params.int_value(name)
        if not 0 <= code <= 3:
            raise ParamError(
                f"{params.where(name)}: expected an integer 0..3 "
                f"(0 AUX, 1 servo, 2 motor, 3 GPIO), got {code}"
            )
        types.append(OutputType(code))
    rates = tuple(params.float_value(pwm_rate_param(i)) for i in range(N_MIXER_OUTPUTS))
    return tuple(types), rates


@dataclass(frozen=True, eq=False)
class MixOutput:
    """What the board outputs for one command.

    Attributes
    ----------
    raw : numpy.ndarray, float32 (14,)
        Raw output per channel: motors in [0, 1], servos mapped to [0, 1] (0.5 is centre).
    pwm_us : numpy.ndarray, int32 (14,)
        STM32 pulse width per channel, microseconds (1000..2000), truncated as the firmware does.
    types : tuple of str (14,)
        What drives each channel: ``motor``, ``servo``, ``aux`` (nothing written) or ``gpio``.
    max_output : float
        The firmware's saturation divisor (largest |motor output| before scaling, at least 1).
    warnings, errors : tuple of str
        What the firmware would log.
    """

    raw: NDArray[np.float32]
    pwm_us: NDArray[np.int32]
    types: tuple[str, ...]
    max_output: float
    warnings: tuple[str, ...]
    errors: tuple[str, ...]

    def to_json(self) -> dict[str, Any]:
        """The stable JSON form of one mix (``flightmix mix --json``): per channel its type, raw
        output (``null`` where it is not finite) and pulse width in microseconds.

        >>> out = Mixer({"PRIMARY_MIXER": 2}).mix([0, 0, -0.5, 0, 0, 0])
        >>> out.to_json()["outputs"][0]
        {'channel': 0, 'type': 'motor', 'raw': 0.5000000596046448, 'pwm_us': 1500}
        """
        return {
            "outputs": [
                {"channel": i, "type": t, "raw": _json_float(r), "pwm_us": int(p)}
                for i, (t, r, p) in enumerate(zip(self.types, self.raw, self.pwm_us, strict=True))
            ],
            "warnings": list(self.warnings),
            "errors": list(self.errors),
        }


def _json_float(x: object) -> float | None:
    """A float for JSON, or None (``null``) for NaN and infinities (not valid JSON)."""
    v = float(x)  # type: ignore[arg-type]
    return v if math.isfinite(v) else None


@dataclass(frozen=True, eq=False)
class BatchOutput:
    """What the board outputs for N commands: ``raw`` (N, 14) float32, ``pwm_us`` (N, 14) int32,
    ``max_output`` (N,) float32, channel ``types`` (14,), and the warnings and errors of all rows
    (each message once, with how many rows it concerns)."""

    raw: NDArray[np.float32]
    pwm_us: NDArray[np.int32]
    types: tuple[str, ...]
    max_output: NDArray[np.float32]
    warnings: tuple[str, ...]
    errors: tuple[str, ...]


class Mixer:
    """The ROSflight mixer as initialised by the firmware from a parameter set.

    Parameters
    ----------
    params
        A :class:`~flightmix.ParamSet` (or a mapping name -> value); parameters it does not
        hold take the firmware default.

    Attributes
    ----------
    primary, secondary : MixerTable or None
        The tables as applied (``secondary`` is the primary's copy when SECONDARY_MIXER is
        invalid); ``None`` when the primary is invalid.
    output_types : tuple of OutputType (10,)
        The header in force (always the primary's).
    pwm_rate_hz : tuple of float (10,)
        PWM rate of each output in force (50 Hz everywhere when the primary is invalid).
    init_errors, init_warnings : tuple of str
        What the firmware reports at initialisation.

    Saturation is the firmware's scaling step
    (:data:`flightmix.alloc.saturation.FIRMWARE_SCALING`, inside the compiled loop); build one
    from tables with :meth:`from_tables`.

    Examples
    --------
    >>> mixer = Mixer({"PRIMARY_MIXER": 2})
    >>> out = mixer.mix([0, 0, -0.5, 0, 0, 0])
    >>> out.pwm_us[:4].tolist()  # the firmware's float32 inverse: output 1 gets 0.49999988
    [1500, 1499, 1500, 1500]
    """

    def __init__(self, params: ParamsLike = None) -> None:
        if params is None:
            params = ParamSet.empty()
        elif not isinstance(params, ParamSet):
            expect_type(params, Mapping, "params", "a ParamSet or a mapping of names to values")
            params = ParamSet.from_mapping(params)
        self.params: ParamSet = params
        errors: list[str] = []
        warnings: list[str] = []
        primary_id = params.int_value("PRIMARY_MIXER")
        secondary_id = params.int_value("SECONDARY_MIXER")
        use_motor_param = params.int_value("USE_MOTOR_PARAM") != 0

        primary = self._table(params, primary_id, "PRI", as_secondary=False)
        if primary is None:
            errors.append(
                f"Invalid mixer choice: PRIMARY_MIXER = {primary_id} (valid: 0..11); "
                "mixing is disabled and the board will not arm"
            )
            self.primary = None
            self.secondary = None
            self.output_types: tuple[OutputType, ...] = (OutputType.AUX,) * N_MIXER_OUTPUTS
            self.pwm_rate_hz: tuple[float, ...] = (50.0,) * N_MIXER_OUTPUTS
            m_pri = m_sec = np.zeros((N_INPUTS, N_MIXER_OUTPUTS), dtype=np.float32)
        else:
            secondary = self._table(params, secondary_id, "SEC", as_secondary=True)
            if secondary is None:
                secondary = primary
            elif secondary_id in FIXED_WING_IDS:
                warnings.append(
                    f"SECONDARY_MIXER = {secondary_id} is pseudo-inverted by the firmware: "
                    "its fixed-wing gains differ from the same table as primary"
                )
            self.primary = primary
            self.secondary = secondary
            self.output_types = primary.output_types
            self.pwm_rate_hz = primary.pwm_rate_hz
            m_pri, m_sec = primary.matrix, secondary.matrix
            if use_motor_param and primary_id != CUSTOM_MIXER_ID:
                warnings.append(
                    "USE_MOTOR_PARAM = 1 with a canned primary mixer: canned mixers assume "
                    "USE_MOTOR_PARAM = 0 and the outputs will be scaled incorrectly"
                )
        kq = params.float_value("MOTOR_KV")
        self._use_motor_param = use_motor_param and not params.int_value("FIXED_WING")
        if self._use_motor_param and primary is not None and kq < MIN_MOTOR_KV:
            errors.append("MOTOR_KV is below 1e-7: every motor output is 0 (USE_MOTOR_PARAM = 1)")
        if primary is not None:
            warnings.extend(_header_warnings(params, primary))
        unknown = params.unknown_names()
        if unknown:
            warnings.append(
                "parameters the board does not have (rosflight_io skips them): "
                + ", ".join(unknown)
            )
        self.init_errors: tuple[str, ...] = tuple(errors)
        self.init_warnings: tuple[str, ...] = tuple(warnings)
        self._m_pri = np.ascontiguousarray(m_pri, dtype=np.float32)
        self._m_sec = np.ascontiguousarray(m_sec, dtype=np.float32)
        self._mats = np.stack([self._rows_for(w) for w in range(4)])
        self._live_rows = k.live_rows_of(self._mats)
        self._icfg, self._fcfg = self._config(params, enabled=primary is not None, kq=kq)
        self._default_battery = params.float_value("BATT_VOLT_MAX")
        self._default_channels = self._channels(None)

    @classmethod
    def from_tables(
        cls,
        primary: MixerTable,
        secondary: MixerTable | None = None,
        *,
        motor_model: RotorModel | None = None,
        battery_max_v: float | None = None,
        idle: float | None = None,
        fixed_wing: bool = False,
        throttle_axis: int = 2,
        spin_when_armed: bool = True,
        params: ParamsLike = None,
    ) -> Mixer:
        """The firmware-equivalent mixer of tables given directly (not read from parameters).

        The tables are loaded as the firmware loads a custom mixer (``PRIMARY_MIXER = 11``):
        their matrices (float32, input x output) are applied as they are, and the header
        (output types, PWM rates) is the primary's. The same kernel then mixes, bit for bit.

        Parameters
        ----------
        primary
            The primary table (any :class:`MixerTable`: canned, custom or designed).
        secondary
            The secondary table (used without RC override); ``None``: the primary throughout
            (``SECONDARY_MIXER = 255``).
        motor_model
            With one: ``USE_MOTOR_PARAM = 1`` and the motor constants of this
            :class:`~flightmix.model.motor.RotorModel` (inputs in N and N m, motor outputs
            Omega^2); without: throttle units.
        battery_max_v
            BATT_VOLT_MAX (the default battery voltage of :meth:`mix`), V.
        idle
            MOTOR_IDLE_THR.
        fixed_wing, throttle_axis, spin_when_armed
            FIXED_WING, RC_F_AXIS (0..2) and ARM_SPIN_MOTORS.
        params
            Other parameters (REV_AILERON, ...); the tables and the values above win.

        Examples
        --------
        >>> from flightmix.firmware.canned import canned_mixer
        >>> m = Mixer.from_tables(canned_mixer("quad_x"))
        >>> m.mix([0, 0, -0.5, 0, 0, 0]).pwm_us[:4].tolist()
        [1500, 1499, 1500, 1500]
        """
        base = params if isinstance(params, ParamSet) else ParamSet.from_mapping(params or {})
        values: dict[str, object] = {
            "PRIMARY_MIXER": CUSTOM_MIXER_ID,
            "SECONDARY_MIXER": 255 if secondary is None else CUSTOM_MIXER_ID,
            "FIXED_WING": int(bool(fixed_wing)),
            "RC_F_AXIS": int(throttle_axis),
            "ARM_SPIN_MOTORS": int(bool(spin_when_armed)),
            "USE_MOTOR_PARAM": int(motor_model is not None),
        }
        for i in range(N_MIXER_OUTPUTS):
            values[output_type_param(i)] = int(primary.output_types[i])
            values[pwm_rate_param(i)] = float(primary.pwm_rate_hz[i])
        tables: list[tuple[Literal["PRI", "SEC"], MixerTable]] = [("PRI", primary)]
        if secondary is not None:
            tables.append(("SEC", secondary))
        for prefix, table in tables:
            for a in range(N_INPUTS):
                for b in range(N_MIXER_OUTPUTS):
                    values[mixer_param(prefix, a, b)] = float(table.matrix[a, b])
        if motor_model is not None:
            values.update(motor_model.to_params())
        if battery_max_v is not None:
            values["BATT_VOLT_MAX"] = battery_max_v
        if idle is not None:
            values["MOTOR_IDLE_THR"] = idle
        return cls(base.updated(values))

    # -- initialisation -------------------------------------------------------------------------
    @staticmethod
    def _table(
        params: ParamSet, mixer_id: int, prefix: Literal["PRI", "SEC"], *, as_secondary: bool
    ) -> MixerTable | None:
        if 0 <= mixer_id < CUSTOM_MIXER_ID:
            return canned_mixer(mixer_id, as_secondary=as_secondary)
        if mixer_id == CUSTOM_MIXER_ID and prefix == "SEC":
            # No secondary header on the board: the matrix only, under a neutral header.
            return MixerTable(
                "custom", CUSTOM_MIXER_ID, (OutputType.AUX,) * N_MIXER_OUTPUTS,
                (50.0,) * N_MIXER_OUTPUTS, custom_matrix(params, "SEC"),
            )  # fmt: skip
        if mixer_id == CUSTOM_MIXER_ID:
            return custom_table(params, prefix)
        return None

    @staticmethod
    def _config(
        params: ParamSet, *, enabled: bool, kq: float
    ) -> tuple[NDArray[np.int32], NDArray[np.float32]]:
        icfg = np.zeros(k.N_ICFG, dtype=np.int32)
        icfg[k.I_FIXED_WING] = params.int_value("FIXED_WING") != 0
        icfg[k.I_REV_AILERON] = params.int_value("REV_AILERON") != 0
        icfg[k.I_REV_ELEVATOR] = params.int_value("REV_ELEVATOR") != 0
        icfg[k.I_REV_RUDDER] = params.int_value("REV_RUDDER") != 0
        icfg[k.I_THROTTLE_AXIS] = max(-1, min(3, params.int_value("RC_F_AXIS")))
        icfg[k.I_SPIN_WHEN_ARMED] = params.int_value("ARM_SPIN_MOTORS") != 0
        icfg[k.I_USE_MOTOR_PARAM] = params.int_value("USE_MOTOR_PARAM") != 0
        icfg[k.I_MIXING_ENABLED] = enabled
        icfg[k.I_MOTOR_KQ_OK] = kq >= MIN_MOTOR_KV
        fcfg = np.zeros(k.N_FCFG, dtype=np.float32)
        fcfg[k.F_IDLE] = params.float_value("MOTOR_IDLE_THR")
        # The one motor model (flightmix.model.motor); the kernel multiplies in float32.
        c1, k0, kv = RotorModel.from_params(params, DEFAULT_AIR_DENSITY).firmware_constants()
        with np.errstate(over="ignore"):  # extreme motor parameters: float32 inf, as the board
            fcfg[k.F_MOTOR_C1] = c1
            fcfg[k.F_MOTOR_K0] = k0
            fcfg[k.F_MOTOR_KV] = kv
        return icfg, fcfg

    def _rows_for(self, which: int) -> NDArray[np.float32]:
        """The applied matrix for :func:`kernel.matrix_index` ``which``."""
        m = self._m_sec.copy()
        if which & 1:
            m[0:3] = self._m_pri[0:3]
        if which & 2:
            m[3:6] = self._m_pri[3:6]
        m[6:] = self._m_pri[6:]
        return m

    def _channels(
        self, aux: AuxLike | None
    ) -> tuple[NDArray[np.int8], NDArray[np.float32], tuple[str, ...]]:
        """What drives each channel (kernel ``C_*`` codes), aux values, and type labels."""
        aux_types, aux_values = parse_aux(aux)
        kinds = np.zeros(N_OUTPUTS, dtype=np.int8)
        labels = []
        for i in range(N_OUTPUTS):
            if i < N_MIXER_OUTPUTS and self.output_types[i] != OutputType.AUX:
                t = self.output_types[i]
                labels.append(t.label)
                if not self.mixing_enabled:
                    continue
                kinds[i] = {
                    OutputType.SERVO: k.C_MIXER_SERVO,
                    OutputType.MOTOR: k.C_MIXER_MOTOR,
                }.get(t, k.C_NONE)
            else:
                t = OutputType(int(aux_types[i])) if self.mixing_enabled else OutputType.AUX
                labels.append(t.label)
                kinds[i] = {OutputType.SERVO: k.C_AUX_SERVO, OutputType.MOTOR: k.C_AUX_MOTOR}.get(
                    t, k.C_NONE
                )
        return kinds, aux_values, tuple(labels)

    # -- properties -----------------------------------------------------------------------------
    @property
    def uses_motor_model(self) -> bool:
        """True when motor outputs go through the motor model (custom or canned primary with
        USE_MOTOR_PARAM = 1 on a multirotor): they then depend on the battery voltage."""
        return self._use_motor_param and self.mixing_enabled

    @property
    def mixing_enabled(self) -> bool:
        """False when PRIMARY_MIXER is invalid (the firmware disables mixing and arming)."""
        return self.primary is not None

    def applied_matrix(self, override: OverrideLike = 0) -> NDArray[np.float32]:
        """The 10x10 matrix (input x output) actually used under RC override ``override``."""
        matrix: NDArray[np.float32] = self._mats[k.matrix_index(parse_override(override))].copy()
        return matrix

    # -- mixing ---------------------------------------------------------------------------------
    def mix(
        self,
        u: ArrayLike,
        *,
        override: OverrideLike = 0,
        armed: bool = True,
        battery_voltage: float | None = None,
        rho: float = DEFAULT_AIR_DENSITY,
        aux: AuxLike | None = None,
    ) -> MixOutput:
        """Mix one command as the firmware does.

        Parameters
        ----------
        u : array_like (6,) or (10,)
            Fx, Fy, Fz, Qx, Qy, Qz[, u6, u7, u8, u9]; missing pass-through inputs are 0.
        override
            RC override bitfield (0..1023) or ``none``/``attitude``/``throttle``/``both``.
        armed
            Whether the board is armed (disarmed motors output 0).
        battery_voltage
            Filtered battery voltage (V) the motor model divides by; default BATT_VOLT_MAX.
        rho
            Air density (kg/m^3).
        aux
            Aux commands (see :func:`parse_aux`).
        """
        vec = _command_vector(u)
        if type(override) is int and 0 <= override <= 0x3FF:  # fast path for a valid int
            which = k.matrix_index(override)
        else:
            which = k.matrix_index(parse_override(override))
        batt = self._battery(battery_voltage)
        standard = type(rho) is float and rho == DEFAULT_AIR_DENSITY
        r = rho if standard else _finite(rho, "rho", positive=True)
        kinds, aux_values, types = self._default_channels if aux is None else self._channels(aux)
        raw = np.empty((1, N_OUTPUTS), dtype=np.float32)
        pwm = np.empty((1, N_OUTPUTS), dtype=np.int32)
        peak = k.mix_one_compiled(
            vec,
            self._mats,
            self._live_rows,
            which,
            kinds,
            aux_values,
            self._icfg,
            self._fcfg,
            armed if armed is True or armed is False else _armed_flag(armed),
            batt,
            r,
            raw,
            pwm,
        )
        if peak < 0:
            j = int(-peak) - 1
            raise MixerError(
                f"command: {INPUT_LABELS[j]}: expected a finite number that fits in float32, "
                f"got {float(vec[0, j])!r}"
            )
        warnings = self.init_warnings
        if peak > OUTPUT_WARNING_LEVEL:
            warnings = (*warnings, f"Output from mixer is {peak:.6g}! Check mixer")
        if self.yaw_cut_rows(vec):
            warnings = (*warnings, self._yaw_cut_warning(1, 1))
        errors = self.init_errors
        if self._use_motor_param and self.mixing_enabled and batt < 1e-4:
            errors = (*errors, _NO_BATTERY)
        return MixOutput(raw[0], pwm[0], types, peak, warnings, errors)

    def raw_into(self, u: NDArray[np.float64], which: int, raw: NDArray[np.float32]) -> None:
        """The raw outputs of one checked command, into ``raw``: the single-command kernel with
        none of :meth:`mix`'s checks or reporting, for callers that mix many single commands
        (an allocator called every control cycle). Armed, default battery and density, no aux.

        Parameters
        ----------
        u : (1, 10) float64
            Fx, Fy, Fz, Qx, Qy, Qz, u6..u9, finite and within float32.
        which
            The row selection, :func:`flightmix.firmware.kernel.matrix_index` of an override.
        raw : (1, 14) float32
            Where the raw outputs go.
        """
        kinds, aux_values, _ = self._default_channels
        pwm = np.empty((1, N_OUTPUTS), dtype=np.int32)
        k.mix_one_compiled(
            u, self._mats, self._live_rows, which, kinds, aux_values, self._icfg, self._fcfg,
            True, self._default_battery, DEFAULT_AIR_DENSITY, raw, pwm,
        )  # fmt: skip

    def mix_batch(
        self,
        commands: ArrayLike,
        *,
        override: OverrideLike | ArrayLike = 0,
        armed: bool | ArrayLike = True,
        battery_voltage: float | ArrayLike | None = None,
        rho: float = DEFAULT_AIR_DENSITY,
        aux: AuxLike | None = None,
        out: BatchOutput
        | tuple[NDArray[np.float32], NDArray[np.int32], NDArray[np.float32]]
        | None = None,
        parallel: bool | None = None,
    ) -> BatchOutput:
        """Mix N commands; row n of the result equals ``mix(commands[n], ...)`` bit for bit.

        Parameters
        ----------
        commands : array_like (N, 6) or (N, 10)
            One command per row (see :meth:`mix`).
        override : int, str or array_like (N,)
            One override for all rows, or one per row.
        armed : bool or array_like (N,)
            One armed flag for all rows, or one per row.
        battery_voltage : float, array_like (N,) or None
            Battery voltage (V) for all rows, or one per row; default BATT_VOLT_MAX.
        rho, aux
            As in :meth:`mix`, for all rows.
        out : BatchOutput or (raw, pwm_us, max_output), optional
            Arrays the caller owns to write into instead of new ones: ``raw`` (N, 14) float32,
            ``pwm_us`` (N, 14) int32, ``max_output`` (N,) float32, contiguous (a previous
            result of the same size will do). The result holds these arrays. Fresh arrays of
            millions of rows cost more in page faults than the mixing itself. ``raw`` and
            ``pwm_us`` may be Fortran-ordered (``order="F"``): each output's column is then
            contiguous, as columnar formats (Arrow, Parquet) take it without a copy.
        parallel : bool or None
            Mix on every core (numba's threads) or on the calling thread only; by default on
            every core from 2,048 rows. One thread is the better choice when other threads of
            the program keep the cores busy (a replay's reader and writer do): numba's
            workers would compete with them.
        """
        cmd = _command_matrix(commands)
        n = cmd.shape[0]
        which = _per_row_override(override, n)
        arm = _per_row_flag(armed, n)
        if battery_voltage is None or np.ndim(battery_voltage) == 0:
            batt = np.array([self._battery(battery_voltage)], dtype=np.float32)  # type: ignore[arg-type]
        else:
            batt = _per_row_float(battery_voltage, n, "battery_voltage")
        r = _finite(rho, "rho", positive=True)
        kinds, aux_values, types = self._default_channels if aux is None else self._channels(aux)
        if out is None:
            raw = np.empty((n, N_OUTPUTS), dtype=np.float32)
            pwm = np.empty((n, N_OUTPUTS), dtype=np.int32)
            peak = np.empty(n, dtype=np.float32)
        else:
            raw, pwm, peak = _out_arrays(out, n)
        if n:
            threads = n >= k.PARALLEL_MIN_ROWS if parallel is None else parallel
            kernel = k.mix_many_parallel if threads else k.mix_many_serial
            # Fortran-ordered outputs go to the kernel as their (14, N) transposes.
            columns = not raw.flags.c_contiguous
            kernel(
                cmd,
                self._mats,
                self._live_rows,
                which,
                kinds,
                aux_values,
                self._icfg,
                self._fcfg,
                arm,
                batt,
                r,
                raw.T if columns else raw,
                pwm.T if columns else pwm,
                peak,
                columns,
            )
        if n and peak.min() < 0:
            row = int(np.argmax(peak < 0))
            j = int(-peak[row]) - 1
            raise MixerError(
                f"commands: row {row} input {j} ({INPUT_LABELS[j]}): {float(cmd[row, j])!r} is "
                "not a finite number that fits in float32"
            )
        over = int(np.count_nonzero(peak > OUTPUT_WARNING_LEVEL))
        low = 0
        if self._use_motor_param and self.mixing_enabled and n:
            low = int(np.count_nonzero(batt < 1e-4)) * (n if batt.shape[0] == 1 else 1)
        warnings, errors = self.batch_report(
            n, over, float(peak.max()) if over else 1.0, low, yaw_cut=self.yaw_cut_rows(cmd)
        )
        return BatchOutput(raw, pwm, types, peak, tuple(warnings), tuple(errors))

    def batch_report(
        self, n: int, over: int, largest: float, low_battery: int, *, yaw_cut: int = 0
    ) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """The warnings and errors of a batch of ``n`` commands, ``over`` of them with an
        output above 2 before scaling (the ``largest`` of them), ``low_battery`` mixed with
        the battery below 1e-4 V, ``yaw_cut`` whose yaw command the motor model's idle cut
        dropped (:meth:`yaw_cut_rows`): what :meth:`mix_batch` reports, for batches mixed in
        parts."""
        warnings = list(self.init_warnings)
        if over:
            warnings.append(
                f"Output from mixer above {OUTPUT_WARNING_LEVEL:g} in {over} of {n} commands "
                f"(largest {largest:.6g})! Check mixer"
            )
        if yaw_cut:
            warnings.append(self._yaw_cut_warning(yaw_cut, n))
        errors = list(self.init_errors)
        if low_battery:
            errors.append(f"{_NO_BATTERY} ({low_battery} of {n} commands)")
        return tuple(warnings), tuple(errors)

    def yaw_cut_rows(self, commands: NDArray[np.floating]) -> int:
        """How many rows of ``commands`` (N, 6..10) have a yaw command that the firmware drops
        only because of the motor model (``USE_MOTOR_PARAM = 1``): ``|u[RC_F_AXIS]|`` below
        ``MOTOR_IDLE_THR`` and ``Qz`` not 0. With the motor model the throttle input is in
        newtons while ``MOTOR_IDLE_THR`` is a throttle fraction, so the cut happens at a
        thrust that is far below the idle throttle it is meant for; 0 without the model."""
        if not (self._use_motor_param and self.mixing_enabled) or commands.shape[0] == 0:
            return 0
        axis = int(self._icfg[k.I_THROTTLE_AXIS])
        axis = axis if 0 <= axis <= 2 else 2
        thrust = np.abs(commands[:, axis].astype(np.float32))
        cut = (thrust < self._fcfg[k.F_IDLE]) & (commands[:, 5] != 0)
        return int(np.count_nonzero(cut))

    def _yaw_cut_warning(self, rows: int, n: int) -> str:
        where = "the command" if n == 1 else f"{rows} of {n} commands"
        axis = int(self._icfg[k.I_THROTTLE_AXIS])
        name = INPUT_LABELS[axis if 0 <= axis <= 2 else 2]
        return (
            f"yaw (Qz) of {where} cut to 0: |{name}| is below MOTOR_IDLE_THR = "
            f"{float(self._fcfg[k.F_IDLE]):.6g}, which USE_MOTOR_PARAM = 1 compares with a force "
            "in newtons"
        )

    def mix_chunks(
        self,
        commands: ArrayLike,
        *,
        chunk_rows: int = 65536,
        override: OverrideLike | ArrayLike = 0,
        armed: bool | ArrayLike = True,
        battery_voltage: float | ArrayLike | None = None,
        rho: float = DEFAULT_AIR_DENSITY,
        aux: AuxLike | None = None,
    ) -> Iterator[tuple[int, BatchOutput]]:
        """Mix a very large batch ``chunk_rows`` rows at a time: yields ``(first row, part)``.

        ``commands`` may be a memory-mapped array larger than memory (``numpy.load(...,
        mmap_mode="r")``); per-row ``override``, ``armed`` and ``battery_voltage`` are sliced
        alongside. Each part is :meth:`mix_batch` of those rows, written into the same buffers
        every time: copy what you keep before the next part (memory stays bounded).
        """
        cmds = np.asarray(commands)
        n = cmds.shape[0] if cmds.ndim else 0
        size = max(1, min(int(chunk_rows), n))
        buffers = (
            np.empty((size, N_OUTPUTS), dtype=np.float32),
            np.empty((size, N_OUTPUTS), dtype=np.int32),
            np.empty(size, dtype=np.float32),
        )

        def part(x: object, a: int, b: int) -> object:
            return x if x is None or np.ndim(x) == 0 else np.asarray(x)[a:b]  # type: ignore[arg-type]

        for start in range(0, n, size):
            stop = min(n, start + size)
            m = stop - start
            yield (
                start,
                self.mix_batch(
                    cmds[start:stop],
                    override=part(override, start, stop),  # type: ignore[arg-type]
                    armed=part(armed, start, stop),  # type: ignore[arg-type]
                    battery_voltage=part(battery_voltage, start, stop),  # type: ignore[arg-type]
                    rho=rho,
                    aux=aux,
                    out=(buffers[0][:m], buffers[1][:m], buffers[2][:m]),
                ),
            )

    def kernel_inputs(
        self,
    ) -> tuple[
        NDArray[np.float32],
        NDArray[np.int8],
        NDArray[np.int8],
        NDArray[np.float32],
        NDArray[np.int32],
        NDArray[np.float32],
    ]:
        """The arrays the compiled loop takes (``mats, live_rows, kinds, aux_values, icfg,
        fcfg``; see :func:`flightmix.firmware.kernel.mix_many`), with no aux commands: for
        callers that mix from compiled code (the simulator). Do not modify them."""
        kinds, aux_values, _ = self._default_channels
        return self._mats, self._live_rows, kinds, aux_values, self._icfg, self._fcfg

    def _battery(self, battery_voltage: float | None) -> float:
        if battery_voltage is None:
            return self._default_battery
        return _finite(battery_voltage, "battery_voltage")

    def __repr__(self) -> str:
        p = self.primary.name if self.primary else "invalid"
        s = self.secondary.name if self.secondary else "invalid"
        return f"<Mixer primary={p} secondary={s}>"


_NO_BATTERY = (
    "Battery voltage is below 1e-4 V: the motor model gives 0 on every motor (USE_MOTOR_PARAM "
    "= 1), so the motors sit at 0, or at MOTOR_IDLE_THR armed with ARM_SPIN_MOTORS, whatever "
    "the command"
)


def _header_warnings(params: ParamSet, primary: MixerTable) -> list[str]:
    """What the firmware does silently with this header and mode that a user should know."""
    out = []
    for i, (t, rate) in enumerate(zip(primary.output_types, primary.pwm_rate_hz, strict=True)):
        if t in (OutputType.SERVO, OutputType.MOTOR) and rate == 0:
            out.append(
                f"{pwm_rate_param(i)} = 0 on a {t.label} output: the STM32 driver divides by zero"
            )
        elif t in (OutputType.SERVO, OutputType.MOTOR) and rate >= DSHOT_MIN_RATE_HZ:
            out.append(
                f"{pwm_rate_param(i)} = {rate:g} selects DShot: the board sends "
                "trunc(raw * 1999 + 48), not the pulse width shown"
            )
    fixed_wing_table = primary.id in FIXED_WING_IDS
    if params.int_value("FIXED_WING") != int(fixed_wing_table) and primary.id != CUSTOM_MIXER_ID:
        out.append(
            f"FIXED_WING = {params.int_value('FIXED_WING')} with the "
            f"{'fixed-wing' if fixed_wing_table else 'multirotor'} mixer {primary.name}: "
            f"the {'fixed-wing' if params.int_value('FIXED_WING') else 'multirotor'} path is used"
        )
    if primary.id == 0:
        out.append(
            "ESC calibration mixes +Fz to every output while RC throttle arrives as -Fz: "
            "the outputs stay at 0 or idle unless Fz is positive"
        )
    return out


#: PWM rates at or above this select DShot on the STM32 boards (Hz).
DSHOT_MIN_RATE_HZ = 150_000.0


def _finite(x: object, name: str, *, positive: bool = False) -> float:
    """``x`` as a float that fits in float32 (and is > 0 if ``positive``), else MixerError."""
    try:
        v = float(x)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise MixerError(f"{name}: expected a number, got {short(x)}") from None
    if not abs(v) <= FLOAT32_MAX:
        raise MixerError(f"{name}: expected a finite number that fits in float32, got {short(x)}")
    if positive and not v > 0:
        raise MixerError(f"{name}: expected a positive number, got {short(x)}")
    return v


def _command_vector(u: ArrayLike) -> NDArray[np.float64]:
    """One command as a (1, 6) or (1, 10) float64 array; the kernel checks the values."""
    try:
        a = np.array((u,), dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise MixerError(f"command: expected 6 or 10 numbers, got {short(u)}") from None
    if a.ndim != 2 or a.shape[1] not in (6, N_INPUTS):
        shape = np.shape(u)
        raise MixerError(
            f"command: expected 6 or 10 values (Fx, Fy, Fz, Qx, Qy, Qz[, u6..u9]), "
            f"got shape {shape}"
        )
    return a


def _command_matrix(commands: ArrayLike) -> NDArray[np.floating]:
    """Commands as a C-contiguous float32 or float64 (N, 6|10) array; the kernel checks the
    values (and rounds them to float32) without copying a float array."""
    try:
        a = np.asarray(commands)
    except (TypeError, ValueError):
        raise MixerError("commands: expected an (N, 6) or (N, 10) array of numbers") from None
    if a.ndim != 2 or a.shape[1] not in (6, N_INPUTS):
        raise MixerError(f"commands: expected shape (N, 6) or (N, 10), got {a.shape}")
    if a.dtype.kind not in "iuf" or a.dtype == np.float16:
        raise MixerError(f"commands: expected real numbers, got dtype {a.dtype}")
    if a.dtype in (np.float32, np.float64) and a.flags.c_contiguous:
        return a
    return np.ascontiguousarray(a, dtype=np.float64)


def _per_row_override(override: object, n: int) -> NDArray[np.int8]:
    """The kernel's matrix index for one override, or one per command."""
    if isinstance(override, int | str | float | np.integer | np.floating):
        return np.array([k.matrix_index(parse_override(override))], dtype=np.int8)  # type: ignore[arg-type]
    a = np.asarray(override)
    if a.shape != (n,):
        raise MixerError(f"override: expected one value or {n} (one per command), got {a.shape}")
    if a.dtype.kind in "USO":
        bits = np.array([parse_override(str(x)) for x in a], dtype=np.int32)
    elif a.dtype.kind in "iuf":
        if a.dtype.kind == "f" and not np.array_equal(a, np.round(a)):
            raise MixerError("override: per-command values must be integers 0..1023")
        if a.size and (a.min() < 0 or a.max() > 0x3FF):
            raise MixerError("override: per-command values must be integers 0..1023")
        bits = a.astype(np.int32)
    else:
        raise MixerError(f"override: per-command values must be integers 0..1023, got {a.dtype}")
    thr = (bits & k.THROTTLE_OVERRIDE_MASK) != 0
    att = (bits & k.ATTITUDE_OVERRIDE_MASK) != 0
    index: NDArray[np.int8] = (thr.astype(np.int8) | (att.astype(np.int8) << 1)).astype(np.int8)
    return index


def _out_arrays(
    out: object, n: int
) -> tuple[NDArray[np.float32], NDArray[np.int32], NDArray[np.float32]]:
    """The caller's output arrays for ``mix_batch(..., out=...)``, checked."""
    arrays: Any = (out.raw, out.pwm_us, out.max_output) if isinstance(out, BatchOutput) else out
    try:
        raw, pwm, peak = arrays
    except (TypeError, ValueError):
        raise MixerError("out: expected a BatchOutput or (raw, pwm_us, max_output)") from None
    for name, a, dtype, shape in (
        ("raw", raw, np.float32, (n, N_OUTPUTS)),
        ("pwm_us", pwm, np.int32, (n, N_OUTPUTS)),
        ("max_output", peak, np.float32, (n,)),
    ):
        if not isinstance(a, np.ndarray) or a.dtype != dtype or a.shape != shape:
            raise MixerError(
                f"out: {name}: expected a {np.dtype(dtype).name} array of shape {shape}, got "
                f"{getattr(a, 'dtype', type(a).__name__)} {getattr(a, 'shape', '')}"
            )
        if not (a.flags.c_contiguous or a.flags.f_contiguous) or not a.flags.writeable:
            raise MixerError(f"out: {name}: expected a writable contiguous array")
    if raw.flags.c_contiguous != pwm.flags.c_contiguous:
        raise MixerError("out: raw and pwm_us: expected the same memory order (both C or both F)")
    return raw, pwm, peak


def _armed_flag(flag: object) -> bool:
    """One armed flag: a bool or 0/1 (anything else is a mistake, not 'truthy')."""
    if isinstance(flag, bool | np.bool_):
        return bool(flag)
    if isinstance(flag, int | np.integer) and int(flag) in (0, 1):
        return bool(flag)
    raise MixerError(f"armed: expected True/False (or 1/0), got {short(flag)}")


def _per_row_flag(flag: object, n: int) -> NDArray[np.uint8]:
    if np.ndim(flag) == 0:  # type: ignore[arg-type]
        return np.array([1 if _armed_flag(flag) else 0], dtype=np.uint8)
    a = np.asarray(flag)
    if a.shape != (n,):
        raise MixerError(f"armed: expected one value or {n} (one per command), got {a.shape}")
    if a.dtype != np.bool_ and not (a.dtype.kind in "iu" and np.isin(a, (0, 1)).all()):
        raise MixerError("armed: per-command values must be booleans or 0/1")
    return a.astype(np.uint8)


def _per_row_float(x: object, n: int, name: str) -> NDArray[np.float32]:
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise MixerError(
            f"{name}: expected one number or {n} (one per command), got {short(x)}"
        ) from None
    if a.shape != (n,):
        raise MixerError(f"{name}: expected one value or {n} (one per command), got {a.shape}")
    if not (np.abs(a) <= FLOAT32_MAX).all():
        row = int(np.argmin(np.abs(a) <= FLOAT32_MAX))
        raise MixerError(
            f"{name}: row {row}: expected a finite number that fits in float32, got {a[row]!r}"
        )
    return a.astype(np.float32)

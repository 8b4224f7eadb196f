"""The firmware-equivalent mixer: initialised from a parameter set, then one or many mixes.

:class:`Mixer` does what ``Mixer::init_mixing`` does with a parameter set (invalid primary ->
mixing disabled and an error; invalid secondary -> a copy of the primary; custom matrices loaded
as they are; canned tables pseudo-inverted) and then mixes commands exactly as
``Mixer::mix_output`` and the output stage do, in float32 (:mod:`flightmix.firmware._kernel`).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Literal, TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flightmix.errors import MixerError, expect_type
from flightmix.firmware import _kernel as k
from flightmix.firmware._canned import CUSTOM_MIXER_ID, FIXED_WING_IDS
from flightmix.firmware._mix_inputs import (
    AuxLike,
    OverrideLike,
    armed_flag,
    command_matrix,
    command_vector,
    finite_number,
    parse_aux,
    parse_override,
    per_row_flag,
    per_row_float,
    per_row_override,
)
from flightmix.firmware._mix_output import BatchOutput, MixOutput, out_arrays
from flightmix.firmware._mixer_init import (
    applied_table,
    header_warnings,
    kernel_config,
)
from flightmix.firmware._tables import MixerTable, OutputType
from flightmix.model import DEFAULT_AIR_DENSITY, INPUT_LABELS, MIN_MOTOR_KV, RotorModel
from flightmix.params import (
    N_INPUTS,
    N_MIXER_OUTPUTS,
    N_OUTPUTS,
    ParamSet,
    mixer_param,
    output_type_param,
    pwm_rate_param,
)

__all__ = ["OUTPUT_WARNING_LEVEL", "BatchOutput", "MixOutput", "Mixer", "ParamsLike"]

#: The firmware warns when the largest motor output before scaling exceeds this.
OUTPUT_WARNING_LEVEL = 2.0

ParamsLike: TypeAlias = ParamSet | Mapping[str, object] | None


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
    (:data:`flightmix.alloc._saturation.FIRMWARE_SCALING`, inside the compiled loop); build one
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

        primary = applied_table(params, primary_id, "PRI", as_secondary=False)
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
            secondary = applied_table(params, secondary_id, "SEC", as_secondary=True)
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
            warnings.extend(header_warnings(params, primary))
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
        self._icfg, self._fcfg = kernel_config(params, enabled=primary is not None, kq=kq)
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
            :class:`~flightmix.model.RotorModel` (inputs in N and N m, motor outputs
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
        >>> from flightmix.firmware._canned import canned_mixer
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
        vec = command_vector(u)
        if type(override) is int and 0 <= override <= 0x3FF:  # fast path for a valid int
            which = k.matrix_index(override)
        else:
            which = k.matrix_index(parse_override(override))
        batt = self._battery(battery_voltage)
        standard = type(rho) is float and rho == DEFAULT_AIR_DENSITY
        r = rho if standard else finite_number(rho, "rho", positive=True)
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
            armed if armed is True or armed is False else armed_flag(armed),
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
            The row selection, :func:`flightmix.firmware.matrix_index` of an override.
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
        cmd = command_matrix(commands)
        n = cmd.shape[0]
        which = per_row_override(override, n)
        arm = per_row_flag(armed, n)
        if battery_voltage is None or np.ndim(battery_voltage) == 0:
            batt = np.array([self._battery(battery_voltage)], dtype=np.float32)  # type: ignore[arg-type]
        else:
            batt = per_row_float(battery_voltage, n, "battery_voltage")
        r = finite_number(rho, "rho", positive=True)
        kinds, aux_values, types = self._default_channels if aux is None else self._channels(aux)
        if out is None:
            raw = np.empty((n, N_OUTPUTS), dtype=np.float32)
            pwm = np.empty((n, N_OUTPUTS), dtype=np.int32)
            peak = np.empty(n, dtype=np.float32)
        else:
            raw, pwm, peak = out_arrays(out, n)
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
        fcfg``; see :func:`flightmix.firmware._kernel.mix_many`), with no aux commands: for
        callers that mix from compiled code (the simulator). Do not modify them."""
        kinds, aux_values, _ = self._default_channels
        return self._mats, self._live_rows, kinds, aux_values, self._icfg, self._fcfg

    def _battery(self, battery_voltage: float | None) -> float:
        if battery_voltage is None:
            return self._default_battery
        return finite_number(battery_voltage, "battery_voltage")

    def __repr__(self) -> str:
        p = self.primary.name if self.primary else "invalid"
        s = self.secondary.name if self.secondary else "invalid"
        return f"<Mixer primary={p} secondary={s}>"


_NO_BATTERY = (
    "Battery voltage is below 1e-4 V: the motor model gives 0 on every motor (USE_MOTOR_PARAM "
    "= 1), so the motors sit at 0, or at MOTOR_IDLE_THR armed with ARM_SPIN_MOTORS, whatever "
    "the command"
)

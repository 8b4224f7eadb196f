"""The firmware's per-command mixing loop, compiled with numba when it is installed.

One function, :func:`_mix_block`, does what ``Mixer::mix_output`` and the output stage do, for
a block of commands at a time, in float32 and in the firmware's order of operations.
:func:`mix_row` (a single mix, for the simulator and :func:`mix_one`) and :func:`mix_many` (a
batch; compiled serially and with ``prange`` over blocks for both cores) both call it, so a
batch row and a single mix give the same bits. Without numba the same Python code runs
(slowly) on numpy float32 scalars and gives the same bits. Set ``FLIGHTMIX_NO_JIT=1`` to force
that.

Inputs are plain arrays (see :func:`mix_many`); :mod:`flightmix.firmware._mixer` builds them.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from flightmix.jit import njit as _njit
from flightmix.jit import prange

# Indices into the integer configuration array.
I_FIXED_WING = 0
I_REV_AILERON = 1
I_REV_ELEVATOR = 2
I_REV_RUDDER = 3
I_THROTTLE_AXIS = 4
I_SPIN_WHEN_ARMED = 5
I_USE_MOTOR_PARAM = 6
I_MIXING_ENABLED = 7
I_MOTOR_KQ_OK = 8
N_ICFG = 9

# Indices into the float configuration array.
F_IDLE = 0  # MOTOR_IDLE_THR
F_MOTOR_C1 = 1  # D^5 C_Q R / (4 pi^2 K_Q); multiplied by rho per command
F_MOTOR_K0 = 2  # R i0 (V)
F_MOTOR_KV = 3  # K_V (V s/rad)
N_FCFG = 4

#: The largest float32 (a command beyond it cannot reach the board).
FLOAT32_MAX = float(np.finfo(np.float32).max)

ATTITUDE_OVERRIDE_MASK = 0x1DD
THROTTLE_OVERRIDE_MASK = 0x222

# What drives each of the 14 output channels (``channel_kinds``).
C_NONE = 0  # AUX output without a servo/motor aux command, or a GPIO output: not written
C_MIXER_SERVO = 1
C_MIXER_MOTOR = 2
C_AUX_SERVO = 3
C_AUX_MOTOR = 4


def matrix_index(override: int) -> int:
    """Which of the four row combinations an RC override bitfield selects.

    Bit 0: throttle rows (Fx, Fy, Fz) from the primary; bit 1: attitude rows (Qx, Qy, Qz) from
    the primary. Rows u6..u9 always come from the primary.
    """
    return (1 if override & THROTTLE_OVERRIDE_MASK else 0) | (
        2 if override & ATTITUDE_OVERRIDE_MASK else 0
    )


def live_rows_of(mats: np.ndarray) -> np.ndarray:
    """The ``live_rows`` table of ``mats`` (4, 10, 10): non-zero rows of each, then their count."""
    table = np.zeros((mats.shape[0], 11), dtype=np.int8)
    for w in range(mats.shape[0]):
        rows = [j for j in range(10) if np.any(mats[w, j] != 0)]
        table[w, : len(rows)] = rows
        table[w, 10] = len(rows)
    return table


#: Rows a block is mixed in at a time (its scratch columns stay in the first-level cache), and
#: the task a batch is shared among threads in.
CHUNK_ROWS = 256

#: Batches from this many rows are mixed on every core (below it, starting threads costs more).
PARALLEL_MIN_ROWS = 2048

# Rows of the float32 scratch of a block: inputs u (10), mixer outputs (10), raw outputs (14),
# each row's max_output and saturation scale.
_S_U = 0
_S_OUT = 10
_S_RAW = 20
_S_PEAK = 34
_S_SCALE = 35
SCRATCH_ROWS = 36


def _saturate_block(
    out: np.ndarray,
    count: int,
    kinds: np.ndarray,
    fixed_wing: bool,
    peak: np.ndarray,
    scale: np.ndarray,
) -> None:
    """The firmware's saturation step on the first ``count`` columns of the mixer outputs
    ``out`` (float32 (10, >= count), one column per command), in place.

    On the multirotor path, when the largest |motor output| of a command exceeds 1, each of its
    motor outputs is multiplied by ``1 / max |motor|`` (float32); servos and the fixed-wing path
    are left alone. Writes each command's firmware ``max_output`` (at least 1) to ``peak``
    (float32 (>= count,)); ``scale`` is scratch of the same size. The one implementation of
    the step (:class:`flightmix.alloc._saturation.FirmwareScaling` runs it too).
    """
    one = np.float32(1.0)
    for b in range(count):
        peak[b] = one
    if fixed_wing:
        return
    for i in range(10):
        if kinds[i] == C_MIXER_MOTOR:
            for b in range(count):
                a = abs(out[i, b])
                peak[b] = a if a > peak[b] else peak[b]  # a NaN output is never the peak
    for b in range(count):
        scale[b] = one / peak[b] if peak[b] > one else one  # x * 1 is x, bit for bit
    for i in range(10):
        if kinds[i] == C_MIXER_MOTOR:
            for b in range(count):
                out[i, b] = out[i, b] * scale[b]


def saturate_rows(
    outputs: np.ndarray, kinds: np.ndarray, fixed_wing: bool, max_output: np.ndarray
) -> None:
    """:func:`_saturate_block` on each row of ``outputs`` (N, 10) float32, in place; writes
    each row's ``max_output`` (N,)."""
    n = outputs.shape[0]
    cols = np.empty((10, n), dtype=np.float32)
    for r in range(n):
        for i in range(10):
            cols[i, r] = outputs[r, i]
    scale = np.empty(n, dtype=np.float32)
    saturate_block(cols, n, kinds, fixed_wing, max_output, scale)
    for r in range(n):
        for i in range(10):
            outputs[r, i] = cols[i, r]


def _mix_block(
    u_in: np.ndarray,
    first: int,
    count: int,
    mats: np.ndarray,
    live_rows: np.ndarray,
    which: np.ndarray,
    kinds: np.ndarray,
    aux_values: np.ndarray,
    icfg: np.ndarray,
    fcfg: np.ndarray,
    armed: np.ndarray,
    battery: np.ndarray,
    rho: np.float32,
    raw: np.ndarray,
    pwm: np.ndarray,
    max_output: np.ndarray,
    columns: bool,
) -> None:
    """What ``Mixer::mix_output`` and the output stage do, for the commands ``first`` to
    ``first + count - 1`` (at most :data:`CHUNK_ROWS`): the one implementation of the
    firmware's mixing loop, in float32 and in the firmware's order of operations.

    The block is mixed stage by stage, one command per column of a scratch array, so each step
    runs over all the commands at once (the compiler turns those loops into vector
    instructions); every command still gets exactly the firmware's arithmetic. Arguments as for
    :func:`mix_many`. A command with an input that is not a finite float32 is not mixed: its
    ``max_output`` is ``-(j + 1)`` for the first such input ``j`` and its outputs are left as
    they were.
    """
    zero = np.float32(0.0)
    one = np.float32(1.0)
    half = np.float32(0.5)
    thousand = np.float32(1000.0)
    idle = fcfg[F_IDLE]
    s = np.empty((SCRATCH_ROWS, count), dtype=np.float32)
    pulses = np.empty((14, count), dtype=np.int32)
    u = s[_S_U : _S_U + 10]
    out = s[_S_OUT : _S_OUT + 10]
    res = s[_S_RAW : _S_RAW + 14]
    peak = s[_S_PEAK]
    scale = s[_S_SCALE]

    # The commands, rounded to float32 as the board receives them (missing inputs are 0), and
    # the first input of each that is not a finite float32 (-1: none).
    n_in = u_in.shape[1]
    bad = np.empty(count, dtype=np.int32)
    for b in range(count):
        n = first + b
        bad[b] = -1
        for j in range(n_in):
            x = u_in[n, j]
            if abs(x) <= FLOAT32_MAX:
                u[j, b] = np.float32(x)
            else:
                u[j, b] = zero
                if bad[b] < 0:
                    bad[b] = j
        for j in range(n_in, 10):
            u[j, b] = zero

    fixed_wing = icfg[I_FIXED_WING] != 0
    if icfg[I_MIXING_ENABLED] == 0:
        for i in range(14):
            for b in range(count):
                res[i, b] = zero  # every output 0, pulses 1000 us
        for b in range(count):
            peak[b] = one
    else:
        if fixed_wing:
            for j, flag in ((3, I_REV_AILERON), (4, I_REV_ELEVATOR), (5, I_REV_RUDDER)):
                if icfg[flag] != 0:
                    for b in range(count):
                        u[j, b] = -u[j, b]
        else:
            axis = icfg[I_THROTTLE_AXIS]
            if axis < 0 or axis > 2:
                axis = 2
            for b in range(count):
                u[5, b] = zero if abs(u[axis, b]) < idle else u[5, b]

        # out[i] = sum_j u[j] * M[j, i], accumulated in float32 in the order j = 0..9. Rows of
        # M that are zero everywhere are skipped: a running sum that starts at +0 is never -0,
        # so adding a zero product leaves it as it is. Outputs nothing drives are 0.
        for i in range(10):
            for b in range(count):
                out[i, b] = zero
        if which.shape[0] == 1:
            w = which[0]
            for i in range(10):
                if kinds[i] == C_MIXER_SERVO or kinds[i] == C_MIXER_MOTOR:
                    for live in range(live_rows[w, 10]):
                        j = live_rows[w, live]
                        m = mats[w, j, i]
                        for b in range(count):
                            out[i, b] = out[i, b] + u[j, b] * m
        else:
            for b in range(count):
                w = which[first + b]
                for i in range(10):
                    if kinds[i] == C_MIXER_SERVO or kinds[i] == C_MIXER_MOTOR:
                        acc = zero
                        for live in range(live_rows[w, 10]):
                            j = live_rows[w, live]
                            acc = acc + u[j, b] * mats[w, j, i]
                        out[i, b] = acc

        if icfg[I_USE_MOTOR_PARAM] != 0 and not fixed_wing:
            # The motor model: the output is the voltage that spins the rotor at the speed
            # whose square the mix gave, over the battery voltage.
            kq_ok = icfg[I_MOTOR_KQ_OK] != 0
            c1 = rho * fcfg[F_MOTOR_C1]
            for i in range(10):
                if kinds[i] == C_MIXER_MOTOR:
                    for b in range(count):
                        batt = battery[first + b] if battery.shape[0] > 1 else battery[0]
                        w2 = out[i, b] if out[i, b] > zero else zero
                        if kq_ok and batt >= np.float32(1e-4):
                            volts = c1 * w2 + fcfg[F_MOTOR_K0] + fcfg[F_MOTOR_KV] * np.sqrt(w2)
                            out[i, b] = volts / batt
                        else:
                            out[i, b] = zero
        saturate_block(out, count, kinds, fixed_wing, peak, scale)

        # The output stage: servos map -1..1 to 0..1; motors clip to 0..1 (to the idle throttle
        # when the motors spin while armed; 0 disarmed). Comparisons with NaN are false, so a
        # NaN passes through as it does on the board.
        spin = icfg[I_SPIN_WHEN_ARMED] != 0
        for i in range(14):
            kind = kinds[i]
            mixed = (kind == C_MIXER_SERVO or kind == C_MIXER_MOTOR) and i < 10
            if kind == C_MIXER_SERVO or kind == C_AUX_SERVO:
                for b in range(count):
                    v = out[i, b] if mixed else aux_values[i]
                    v = -one if v < -one else v
                    v = one if v > one else v
                    res[i, b] = v * half + half
            elif kind == C_MIXER_MOTOR or kind == C_AUX_MOTOR:
                for b in range(count):
                    v = out[i, b] if mixed else aux_values[i]
                    r = zero if v < zero else v
                    r = idle if spin and v < idle else r
                    res[i, b] = one if v > one else r
                if armed.shape[0] > 1:
                    for b in range(count):
                        res[i, b] = res[i, b] if armed[first + b] != 0 else zero
                elif armed[0] == 0:
                    for b in range(count):
                        res[i, b] = zero
            else:
                for b in range(count):
                    res[i, b] = zero  # AUX and GPIO outputs are not written

    # STM32 pulse widths: 1000 + 1000 * value clipped to 0..1 (a NaN gives 1000 us).
    for i in range(14):
        for b in range(count):
            c = res[i, b]
            c = one if c > one else c
            c = c if c >= zero else zero
            pulses[i, b] = np.int32(c * thousand + thousand)

    for b in range(count):
        n = first + b
        if bad[b] >= 0:  # not mixed: flagged for the caller, which raises
            max_output[n] = -(bad[b] + 1)
            continue
        max_output[n] = peak[b]
    # Into the caller's arrays: one row per command, or (columns) one row per output, each in
    # the order of its memory (the other order takes twice as long).
    if columns:
        for i in range(14):
            for b in range(count):
                if bad[b] < 0:
                    raw[i, first + b] = res[i, b]
                    pwm[i, first + b] = pulses[i, b]
    else:
        for b in range(count):
            if bad[b] < 0:
                n = first + b
                for i in range(14):
                    raw[n, i] = res[i, b]
                for i in range(14):
                    pwm[n, i] = pulses[i, b]


def _mix_row(
    u_in: np.ndarray,
    n: int,
    mats: np.ndarray,
    live_rows: np.ndarray,
    which: int,
    kinds: np.ndarray,
    aux_values: np.ndarray,
    icfg: np.ndarray,
    fcfg: np.ndarray,
    is_armed: bool,
    batt: np.float32,
    rho: np.float32,
    raw: np.ndarray,
    pwm: np.ndarray,
) -> np.float32:
    """Mix the command ``u_in[n]`` into ``raw[n]`` and ``pwm[n]`` (:func:`_mix_block` of one
    row); returns its max_output (negative when it was not mixed, see :func:`mix_many`)."""
    peak = np.empty(u_in.shape[0], dtype=np.float32)
    # One-element arrays by np.empty (not np.full: numba compiles each allocation routine per
    # type, and np.full costs three of them more, about 0.5 s of a cold first run).
    which_1 = np.empty(1, dtype=np.int8)
    which_1[0] = which
    armed_1 = np.empty(1, dtype=np.uint8)
    armed_1[0] = 1 if is_armed else 0
    batt_1 = np.empty(1, dtype=np.float32)
    batt_1[0] = batt
    mix_block(
        u_in,
        n,
        1,
        mats,
        live_rows,
        which_1,
        kinds,
        aux_values,
        icfg,
        fcfg,
        armed_1,
        batt_1,
        rho,
        raw,
        pwm,
        peak,
        False,
    )
    result: np.float32 = peak[n]
    return result


def mix_one(
    u_in: np.ndarray,
    mats: np.ndarray,
    live_rows: np.ndarray,
    which: int,
    kinds: np.ndarray,
    aux_values: np.ndarray,
    icfg: np.ndarray,
    fcfg: np.ndarray,
    armed: bool,
    batt: float,
    rho: float,
    raw: np.ndarray,
    pwm: np.ndarray,
) -> float:
    """Mix the single command ``u_in[0]`` (float64, rounded to float32 here, as a batch is
    rounded); returns the firmware's max_output (see :func:`mix_many`), or ``-(j + 1)`` without
    mixing when input ``j`` is not a finite number that fits in float32."""
    peak = mix_row(
        u_in, 0, mats, live_rows, which, kinds, aux_values, icfg, fcfg, armed,
        np.float32(batt), np.float32(rho), raw, pwm,
    )  # fmt: skip
    return float(peak)


def mix_many(
    u_in: np.ndarray,
    mats: np.ndarray,
    live_rows: np.ndarray,
    which: np.ndarray,
    kinds: np.ndarray,
    aux_values: np.ndarray,
    icfg: np.ndarray,
    fcfg: np.ndarray,
    armed: np.ndarray,
    battery: np.ndarray,
    rho: float,
    raw: np.ndarray,
    pwm: np.ndarray,
    max_output: np.ndarray,
    columns: bool,
) -> None:
    """Mix every row of ``u_in`` as the firmware does, writing ``raw``, ``pwm``, ``max_output``.

    Parameters
    ----------
    u_in : float32 or float64 (N, 6) or (N, 10)
        Commands Fx, Fy, Fz, Qx, Qy, Qz[, u6..u9] (missing pass-through inputs are 0),
        rounded to float32 as the board receives them.
    mats : float32 (4, 10, 10)
        The applied matrix (input x output) for each :func:`matrix_index`.
    live_rows : int8 (4, 11)
        For each matrix, the indices of its non-zero rows in ascending order, and in column 10
        how many there are (:func:`live_rows_of`).
    which : int8 (N,) or (1,)
        :func:`matrix_index` of each row's RC override (or one for all rows).
    kinds : int8 (14,)
        What drives each channel (``C_*``).
    aux_values : float32 (14,)
        The aux command value per channel.
    icfg : int32 (N_ICFG,), fcfg : float32 (N_FCFG,)
        Configuration (see the ``I_*`` and ``F_*`` indices).
    armed : uint8 (N,) or (1,)
        Armed flag per row (or one for all rows).
    battery : float32 (N,) or (1,)
        Battery voltage (V) the motor model divides by.
    rho : float
        Air density (kg/m^3), rounded to float32.
    raw : float32 (N, 14), pwm : int32 (N, 14), max_output : float32 (N,)
        Raw output values, STM32 pulse widths (us), and the firmware's max_output (the
        saturation divisor, >= 1) of each row; ``-(j + 1)`` for a row that was not mixed
        because its input ``j`` is not a finite number that fits in float32 (its outputs are
        left as they were).
    columns : bool
        ``raw`` and ``pwm`` are (14, N) instead: one row per output (the transpose of an
        (N, 14) Fortran-ordered array, which columnar file formats take without a copy).
    """
    n_rows = u_in.shape[0]
    rho32 = np.float32(rho)
    for first in range(0, n_rows, CHUNK_ROWS):
        mix_block(
            u_in, first, min(CHUNK_ROWS, n_rows - first), mats, live_rows, which, kinds,
            aux_values, icfg, fcfg, armed, battery, rho32, raw, pwm, max_output, columns,
        )  # fmt: skip


def mix_many_threads(
    u_in: np.ndarray,
    mats: np.ndarray,
    live_rows: np.ndarray,
    which: np.ndarray,
    kinds: np.ndarray,
    aux_values: np.ndarray,
    icfg: np.ndarray,
    fcfg: np.ndarray,
    armed: np.ndarray,
    battery: np.ndarray,
    rho: float,
    raw: np.ndarray,
    pwm: np.ndarray,
    max_output: np.ndarray,
    columns: bool,
) -> None:
    """:func:`mix_many` with the blocks shared among threads (numba ``prange``)."""
    n_rows = u_in.shape[0]
    n_blocks = (n_rows + CHUNK_ROWS - 1) // CHUNK_ROWS
    rho32 = np.float32(rho)
    for c in prange(n_blocks):
        first = c * CHUNK_ROWS
        mix_block(
            u_in, first, min(CHUNK_ROWS, n_rows - first), mats, live_rows, which, kinds,
            aux_values, icfg, fcfg, armed, battery, rho32, raw, pwm, max_output, columns,
        )  # fmt: skip


if _njit is not None:
    saturate_block: Callable[..., None] = _njit(cache=True, nogil=True, inline="always")(
        _saturate_block
    )
    saturate_rows_compiled: Callable[..., None] = _njit(cache=True, nogil=True)(saturate_rows)
    mix_block: Callable[..., None] = _njit(cache=True, nogil=True)(_mix_block)
    # Inlined (numba IR) into its callers: a separately compiled mix_row would be optimised
    # again, with the whole mixing loop linked in, inside every caller (about 1 s cold).
    mix_row: Callable[..., np.float32] = _njit(cache=True, nogil=True, inline="always")(_mix_row)
    mix_one_compiled: Callable[..., float] = _njit(cache=True, nogil=True, interpret_first=True)(
        mix_one
    )
    # Separate Python functions: numba's on-disk cache is keyed by function, not by flags.
    mix_many_serial: Callable[..., None] = _njit(cache=True, nogil=True)(mix_many)
    mix_many_parallel: Callable[..., None] = _njit(cache=True, nogil=True, parallel=True)(
        mix_many_threads
    )
else:  # pragma: no cover
    saturate_block = _saturate_block
    saturate_rows_compiled = saturate_rows
    mix_block = _mix_block
    mix_row = _mix_row
    mix_one_compiled = mix_one
    mix_many_serial = mix_many
    mix_many_parallel = mix_many_threads

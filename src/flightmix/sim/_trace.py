"""The trace of a simulated flight as CSV (``flightmix sim -o trace.csv``).

One row per control cycle, columns::

    t_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,qw,qx,qy,qz,roll_rad,pitch_rad,yaw_rad,
    p_rad_s,q_rad_s,r_rad_s,u_0..u_9,raw_0..raw_13,omega_rad_s_0..

(each name carries its unit: NED position m and velocity m/s, the attitude quaternion body ->
NED (no unit), Euler angles rad, body rates rad/s: the state the controller saw at the start of
the cycle; the controller output ``u`` (the mixer's input units); the 14 raw mixer outputs
(0..1, or -1..1 for servos); rotor speeds rad/s, one per rotor in airframe order.)
"""

from __future__ import annotations

import io
import os

import numpy as np

from flightmix.atomic import write_text_atomic
from flightmix.sim._result import SimResult

STATE_COLUMNS: tuple[str, ...] = (
    "t_s", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "qw", "qx", "qy", "qz",
    "roll_rad", "pitch_rad", "yaw_rad", "p_rad_s", "q_rad_s", "r_rad_s",
)  # fmt: skip


def trace_columns(n_rotors: int) -> list[str]:
    """The CSV header for a vehicle with ``n_rotors`` rotors.

    >>> trace_columns(1)[-3:]
    ['raw_12', 'raw_13', 'omega_rad_s_0']
    """
    return (
        list(STATE_COLUMNS)
        + [f"u_{i}" for i in range(10)]
        + [f"raw_{i}" for i in range(14)]
        + [f"omega_rad_s_{i}" for i in range(n_rotors)]
    )


def trace_csv(result: SimResult) -> str:
    """The trace as CSV text (floats with 9 significant digits)."""
    table = np.column_stack(
        [
            result.t_s,
            result.position_m,
            result.velocity_m_s,
            result.quaternion,
            result.euler_rad,
            result.rates_rad_s,
            result.u,
            result.raw,
            result.omega_rad_s,
        ]
    )
    buf = io.StringIO()
    buf.write(",".join(trace_columns(result.omega_rad_s.shape[1])) + "\n")
    np.savetxt(buf, table, fmt="%.9g", delimiter=",")
    return buf.getvalue()


def write_trace(result: SimResult, path: str | os.PathLike[str], *, force: bool = False) -> None:
    """Write the trace CSV to ``path`` atomically (refuses to overwrite unless ``force``)."""
    write_text_atomic(path, trace_csv(result), force=force)

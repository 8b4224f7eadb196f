"""Physical constants and the names of the mixer inputs and wrench axes: one definition each.

Conventions: body frame NED (x forward, y right, z down); mixer inputs in the order
``Fx, Fy, Fz, Qx, Qy, Qz, u6..u9`` (forces in N or throttle units, torques in N m or throttle
units).

>>> WRENCH_AXES == INPUT_LABELS[:6] and TORQUE_AXES == WRENCH_AXES[3:]
True
"""

from __future__ import annotations

#: Standard gravity, m/s^2.
GRAVITY = 9.80665
#: Gravity rosflight_sim's dynamics node pulls with when its ``gravity`` is not set, m/s^2.
ROSFLIGHT_SIM_GRAVITY = 9.81
#: Air density the firmware assumes when no barometer updates it (the standard sea-level
#: density), kg/m^3.
DEFAULT_AIR_DENSITY = 1.225
#: One inch, m (propeller diameters are sold in inches).
INCH_M = 0.0254
#: The firmware treats the motor model as off (every motor output 0) when MOTOR_KV is below
#: this, V s/rad.
MIN_MOTOR_KV = 1e-7

#: Labels of the ten mixer inputs, in order.
INPUT_LABELS: tuple[str, ...] = ("Fx", "Fy", "Fz", "Qx", "Qy", "Qz", "u6", "u7", "u8", "u9")
#: Labels of the six wrench axes, in the order of the mixer inputs.
WRENCH_AXES: tuple[str, ...] = INPUT_LABELS[:6]
#: Labels of the three torque axes.
TORQUE_AXES: tuple[str, ...] = WRENCH_AXES[3:]
#: What each wrench axis means, for messages ("roll torque").
AXIS_NAMES: tuple[str, ...] = (
    "forward force",
    "sideways force",
    "vertical force",
    "roll torque",
    "pitch torque",
    "yaw torque",
)
#: Each wrench axis with what it is for on a multirotor, for check findings ("Qx (roll)").
AXIS_LABELS: tuple[str, ...] = (
    "Fx (forward)",
    "Fy (right)",
    "Fz (throttle)",
    "Qx (roll)",
    "Qy (pitch)",
    "Qz (yaw)",
)
#: The torque axes as pictures and tables name them ("roll Qx").
TORQUE_AXIS_NAMES: tuple[str, ...] = ("roll Qx", "pitch Qy", "yaw Qz")

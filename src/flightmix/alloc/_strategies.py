"""The allocation strategies by name: ``strategy(name, B, lower, upper, **options)``.

=============  =========================================================  ====================
name           what                                                       options
=============  =========================================================  ====================
``firmware``   ROSflight's mixer, bit-exact (:mod:`._firmware`)            none
``px4``        PX4 sequential desaturation (:mod:`._px4`)                  ``airmode`` 0, 1, 2
``ardupilot``  ArduCopter thrust/attitude priority (:mod:`._ardupilot`)    ``yaw_headroom``, ...
``betaflight`` Betaflight throttle shift / airmode (:mod:`._betaflight`)   ``airmode``
``optimal``    exact direct allocation (:mod:`._optimal`)                  ``priority``
=============  =========================================================  ====================

``px4`` follows PX4-Autopilot main as of 2026-03 (``ControlAllocationSequentialDesaturation``
with PX4's mix normalisation; option ``normalize_rpy``, default on as for multirotors) and
reproduces 216 cases computed by PX4's own code within 1e-5. ``ardupilot`` follows
``AP_MotorsMatrix::output_armed_stabilizing``; its input domain is ArduPilot's (throttle
``[0, 1]``: a downward ``Fz`` is throttle 0; yaw at most the whole yaw input), beyond which it
clamps as ArduPilot does.
"""

from __future__ import annotations

from typing import Any

from numpy.typing import ArrayLike

from flightmix.alloc._ardupilot import ArduPilotAllocator
from flightmix.alloc._base import AllocationError, Allocator
from flightmix.alloc._betaflight import BetaflightAllocator
from flightmix.alloc._firmware import FirmwareAllocator
from flightmix.alloc._optimal import OptimalAllocator
from flightmix.alloc._px4 import PX4Allocator

#: Strategy name -> allocator class, in report order.
STRATEGIES: dict[str, type[Allocator]] = {
    "firmware": FirmwareAllocator,
    "px4": PX4Allocator,
    "ardupilot": ArduPilotAllocator,
    "betaflight": BetaflightAllocator,
    "optimal": OptimalAllocator,
}
#: The names, in report order.
STRATEGY_NAMES: tuple[str, ...] = tuple(STRATEGIES)


def strategy(
    name: str, effectiveness: ArrayLike, lower: ArrayLike, upper: ArrayLike, **options: Any
) -> Allocator:
    """The allocator ``name`` for this effectiveness and these bounds.

    Raises
    ------
    AllocationError
        An unknown name, or options / bounds the strategy cannot take.
    """
    cls = STRATEGIES.get(name)
    if cls is None:
        raise AllocationError(
            f"unknown allocation strategy {name!r} (expected one of {', '.join(STRATEGY_NAMES)})"
        )
    try:
        return cls(effectiveness, lower, upper, **options)
    except TypeError as exc:
        raise AllocationError(f"{name}: {exc}") from None

"""Control allocation: how mixer outputs that do not fit the actuators' range are handled.

The firmware's own step (scale every motor by ``1 / max |motor|``) is one implementation of a
small interface (:mod:`flightmix.alloc._saturation`); other strategies sit beside it.
"""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:  # pragma: no cover - at run time see __getattr__
    from flightmix.alloc._base import Allocator, pinv_mixer
    from flightmix.alloc._firmware import FirmwareAllocator
    from flightmix.alloc._strategies import STRATEGY_NAMES, strategy

#: Where each public name is defined: name -> module (imported on first use).
_EXPORTS: dict[str, str] = {
    "STRATEGY_NAMES": "flightmix.alloc._strategies",
    "Allocator": "flightmix.alloc._base",
    "FirmwareAllocator": "flightmix.alloc._firmware",
    "pinv_mixer": "flightmix.alloc._base",
    "strategy": "flightmix.alloc._strategies",
}

__all__ = [
    "STRATEGY_NAMES",
    "Allocator",
    "FirmwareAllocator",
    "pinv_mixer",
    "strategy",
]


def __getattr__(name: str) -> object:
    """Import a public name on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flightmix.alloc' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))

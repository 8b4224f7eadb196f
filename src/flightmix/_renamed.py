"""The module paths of flightmix before issue 23 ("one house"), kept importable.

Issue 23 made every implementation module private (``flightmix.firmware.mixer`` is now
``flightmix.firmware._mixer``; its public names are imported from the package,
``from flightmix.firmware import Mixer``) and moved a few modules to the layer they belong to
(``flightmix.commands`` into ``flightmix.logs``, the parameter schema into ``flightmix.params``,
...). Code written against the old paths (a user's script, a notebook, a tool) still imports:
:func:`install` puts a finder on :data:`sys.meta_path` that answers an old path with a stand-in
module, which looks each name up in the module that holds it now, then in its package's public
names. It does so without a warning: tools that treat any warning as a failure (our fuzzer
imports five of these paths) keep working; the deprecation is stated in docs/api.md and the
changelog. The finder answers only ``flightmix.<package>.<module>`` paths that do not exist
and whose private ``_<module>`` does (or that :data:`MOVED` lists); it never shadows a real
module.
Deprecated: these paths go in a later release.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import types
from collections.abc import Sequence

__all__ = ["MOVED", "install", "new_path"]

#: Old module path -> the module that holds its code now (moves across packages; the renames
#: within a package, ``pkg.mod`` -> ``pkg._mod``, are found without a table).
MOVED: dict[str, str] = {
    "flightmix.commands": "flightmix.logs._commands",
    "flightmix.firmware.schema": "flightmix.params._schema",
    "flightmix.firmware.names": "flightmix.params._names",
    "flightmix.params.diff": "flightmix.firmware._param_diff",
    "flightmix.alloc.inverse": "flightmix.analysis._inverse",
    "flightmix.design.airframe_file": "flightmix.formats._flightmix_file",
}


def new_path(old: str) -> str | None:
    """The module that now holds the code of the old module path ``old``, or ``None`` when
    ``old`` is not an old path of flightmix.

    >>> new_path("flightmix.firmware.mixer")
    'flightmix.firmware._mixer'
    >>> new_path("flightmix.firmware.no_such_module") is None
    True
    """
    if old in MOVED:
        return MOVED[old]
    parts = old.split(".")
    if len(parts) != 3 or parts[0] != "flightmix" or parts[2].startswith("_"):
        return None
    private = f"{parts[0]}.{parts[1]}._{parts[2]}"
    try:
        found = importlib.util.find_spec(private)
    except (ImportError, ValueError):
        return None
    return private if found is not None else None


class _OldPathFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Answers an old module path with a stand-in that forwards to the module's new place."""

    def find_spec(
        self,
        fullname: str,
        path: Sequence[str] | None,
        target: types.ModuleType | None = None,
    ) -> importlib.machinery.ModuleSpec | None:
        if not fullname.startswith("flightmix."):
            return None
        new = new_path(fullname)
        if new is None:
            return None
        return importlib.util.spec_from_loader(fullname, self, origin=new)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType | None:
        return None  # the default: a fresh module object

    def exec_module(self, module: types.ModuleType) -> None:
        spec = module.__spec__
        assert spec is not None and spec.origin is not None
        new = spec.origin
        package = new.rsplit(".", 1)[0]
        holder = importlib.import_module(new)
        public = importlib.import_module(package)

        def forward(name: str) -> object:
            if hasattr(holder, name):
                return getattr(holder, name)
            if name in getattr(public, "__all__", ()):
                return getattr(public, name)
            raise AttributeError(f"module {module.__name__!r} has no attribute {name!r}")

        module.__getattr__ = forward  # type: ignore[method-assign]
        module.__doc__ = f"Deprecated path of {new} (see flightmix._renamed)."


def install() -> None:
    """Put the old-path finder on :data:`sys.meta_path` (once; after the regular finders, so a
    real module always wins)."""
    if not any(isinstance(f, _OldPathFinder) for f in sys.meta_path):
        sys.meta_path.append(_OldPathFinder())

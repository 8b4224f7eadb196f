"""flightmix studio: a local web page to build, check and fly a mixer (docs/studio.md).

A shell beside :mod:`flightmix.cli`: it calls the library, and the library never imports it.
Needs the ``studio`` extra (``pip install 'flightmix[studio]'``: Starlette and uvicorn).
:mod:`flightmix.studio._server` is the web server, :mod:`flightmix.studio._api` the JSON API's
pure handlers, :mod:`flightmix.studio._files` the files of DIR, :mod:`flightmix.studio._board`
the Board panel's link.
"""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:  # pragma: no cover - at run time see __getattr__
    from flightmix.studio._board import BoardSession
    from flightmix.studio._server import build_app, serve

#: Where each public name is defined: name -> module (imported on first use).
_EXPORTS: dict[str, str] = {
    "BoardSession": "flightmix.studio._board",
    "build_app": "flightmix.studio._server",
    "serve": "flightmix.studio._server",
}

__all__ = ["BoardSession", "build_app", "serve"]


def __getattr__(name: str) -> object:
    """Import a public name on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flightmix.studio' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))

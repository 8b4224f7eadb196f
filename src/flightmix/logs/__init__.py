"""Command logs in and output logs out: the exact CSV reader and writer (:mod:`._commands`), the
chunked readers and writers of every log format, and the batch replay through the mixer."""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:  # pragma: no cover - at run time see __getattr__
    from flightmix.logs._readers import CHUNK_ROWS, CSV_BLOCK_BYTES, CsvReader, format_of
    from flightmix.logs._replay import replay, warm_up

#: Where each public name is defined: name -> module (imported on first use).
_EXPORTS: dict[str, str] = {
    "CHUNK_ROWS": "flightmix.logs._readers",
    "CSV_BLOCK_BYTES": "flightmix.logs._readers",
    "CsvReader": "flightmix.logs._readers",
    "format_of": "flightmix.logs._readers",
    "replay": "flightmix.logs._replay",
    "warm_up": "flightmix.logs._replay",
}

__all__ = [
    "CHUNK_ROWS",
    "CSV_BLOCK_BYTES",
    "CsvReader",
    "format_of",
    "replay",
    "warm_up",
]


def __getattr__(name: str) -> object:
    """Import a public name on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flightmix.logs' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))

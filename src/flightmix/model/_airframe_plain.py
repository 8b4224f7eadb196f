"""The airframe as plain data and back (:meth:`flightmix.model.Airframe.to_dict` and
:meth:`~flightmix.model.Airframe.from_dict`), driven by the dataclasses' fields."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import MISSING, Field, fields, is_dataclass
from typing import Any, TypeVar, get_args, get_type_hints

import numpy as np

from flightmix.errors import AirframeError, located

__all__ = ["FORMAT_VERSION", "from_plain", "to_plain"]

_T = TypeVar("_T")

#: Format version of :meth:`Airframe.to_dict` (``flightmix_airframe: 1`` in a file).
FORMAT_VERSION = 1


def _serialised(f: Field[Any]) -> bool:
    """Whether dataclass field ``f`` is part of the value (not where it was read from)."""
    return f.compare and f.name != "source"


def to_plain(obj: Any) -> Any:
    """A dataclass value as plain data, driven by its fields: nested dataclasses become dicts,
    tuples lists; a field whose default is ``None`` is left out while it is ``None``."""
    if is_dataclass(obj) and not isinstance(obj, type):
        out: dict[str, Any] = {}
        for f in fields(obj):
            if not _serialised(f):
                continue
            value = getattr(obj, f.name)
            if value is None and f.default is None:
                continue
            out[f.name] = to_plain(value)
        return out
    if isinstance(obj, tuple | list):
        return [to_plain(v) for v in obj]
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return float(obj)
    return obj


def _part_type(hint: Any) -> type | None:
    """The dataclass a field holds (``Propeller | None``, ``tuple[Rotor, ...]``), if any."""
    if isinstance(hint, type) and is_dataclass(hint):
        return hint
    for arg in get_args(hint):
        found = _part_type(arg)
        if found is not None:
            return found
    return None


def from_plain(cls: type[_T], data: object, path: str, source: str | None) -> _T:
    """A ``cls`` dataclass from :func:`to_plain` data, driven by its fields."""
    if not isinstance(data, Mapping):
        raise AirframeError(
            located(source, None, f"{path or 'airframe'}: expected a mapping, got {data!r}")
        )
    known = {f.name: f for f in fields(cls) if _serialised(f)}  # type: ignore[arg-type]
    hints = get_type_hints(cls)
    kwargs: dict[str, Any] = {}
    for key, value in data.items():
        where = f"{path}.{key}" if path else str(key)
        if key not in known:
            raise AirframeError(
                located(source, None, f"{where}: unknown field (fields: {', '.join(known)})")
            )
        part = _part_type(hints[key])
        if isinstance(value, list | tuple):
            if part is not None:
                kwargs[key] = tuple(
                    from_plain(part, v, f"{where}[{i}]", source) for i, v in enumerate(value)
                )
            else:
                kwargs[key] = _tuples(value)
        elif part is not None and value is not None:
            kwargs[key] = from_plain(part, value, where, source)
        else:
            kwargs[key] = value
    try:
        return cls(**kwargs)
    except TypeError:
        missing = [
            n for n, f in known.items() if n not in kwargs and f.default is MISSING
            and f.default_factory is MISSING
        ]  # fmt: skip
        raise AirframeError(
            located(source, None, f"{path or 'airframe'}: missing {', '.join(missing)}")
        ) from None


def _tuples(value: Any) -> Any:
    """Lists (nested too) as tuples: the dataclasses hold tuples."""
    if isinstance(value, list | tuple):
        return tuple(_tuples(v) for v in value)
    return value

"""ParamSet: an immutable mapping of parameter name -> typed value, as a board holds them."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from flightmix.errors import ParamError, expect_type
from flightmix.params._schema import (
    SCHEMA,
    ParamValue,
    coerce_value,
    spec_of,
)


@dataclass(frozen=True, eq=False)
class ParamSet(Mapping[str, ParamValue]):
    """An immutable set of board parameters: name -> value (``int`` or float32-exact ``float``).

    A ParamSet holds only the parameters it was given; :meth:`value` falls back to the firmware
    default for a board parameter that is absent. Names the board does not have are kept as they
    are (with the type code they came with), so a file read and written back loses nothing.

    Parameters
    ----------
    data
        name -> value. Values of board parameters must already have the board's type.
    type_codes
        name -> MAVLink type code (6 INT32, 9 REAL32) for every name in ``data``.
    source
        Where the set came from (a file name), for messages.
    lines
        name -> line in ``source`` where the parameter was defined, for messages.
    texts
        name -> the value's text as the file wrote it (REAL32 values read from a file): a value
        saved unchanged is written with the same text, so a file read and saved again is the
        same file byte for byte (:func:`flightmix.params.dumps_params`). Not compared.

    Examples
    --------
    >>> p = ParamSet.defaults().updated({"PRIMARY_MIXER": 2})
    >>> p["PRIMARY_MIXER"], p.value("MOTOR_IDLE_THR")
    (2, 0.10000000149011612)
    >>> len(ParamSet.defaults())
    333
    """

    data: Mapping[str, ParamValue]
    type_codes: Mapping[str, int]
    source: str | None = None
    lines: Mapping[str, int] = field(default_factory=dict)
    texts: Mapping[str, str] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "data", MappingProxyType(dict(self.data)))
        object.__setattr__(self, "type_codes", MappingProxyType(dict(self.type_codes)))
        object.__setattr__(self, "lines", MappingProxyType(dict(self.lines)))
        object.__setattr__(self, "texts", MappingProxyType(dict(self.texts)))

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def defaults(cls) -> ParamSet:
        """Every parameter of the board at its firmware default."""
        return cls(
            {n: s.default for n, s in SCHEMA.items()},
            {n: s.type_code for n, s in SCHEMA.items()},
        )

    @classmethod
    def empty(cls) -> ParamSet:
        """A set with no parameters (every :meth:`value` is the firmware default)."""
        return cls({}, {})

    @classmethod
    def from_mapping(cls, values: Mapping[str, object]) -> ParamSet:
        """A set from name -> value, each value parsed by the board's type for that name.

        Raises :class:`ParamError` naming the parameter for an unknown name or a bad value.
        """
        expect_type(values, Mapping, "values", "a mapping of parameter names to values")
        return cls.empty().updated(values)

    def updated(self, changes: Mapping[str, object]) -> ParamSet:
        """A new set with ``changes`` applied (board parameters only, parsed by their type).

        >>> ParamSet.empty().updated({"RC_F_AXIS": "0"})["RC_F_AXIS"]
        0
        >>> ParamSet.empty().updated({"MIXER": 2})
        Traceback (most recent call last):
        ...
        flightmix.errors.ParamError: MIXER: the board has no parameter of that name
        """
        expect_type(changes, Mapping, "changes", "a mapping of parameter names to values")
        data = dict(self.data)
        codes = dict(self.type_codes)
        for name, raw in changes.items():
            spec = spec_of(name)
            try:
                data[name] = coerce_value(spec.kind, raw)
            except ParamError as exc:
                raise ParamError(f"{name}: {exc}") from None
            codes[name] = spec.type_code
        lines = {k: v for k, v in self.lines.items() if k not in changes}
        texts = {k: v for k, v in self.texts.items() if k not in changes}
        return ParamSet(data, codes, self.source, lines, texts)

    def merged_over(self, base: ParamSet) -> ParamSet:
        """``base`` with every parameter of this set written over it (this set wins)."""
        expect_type(base, ParamSet, "base", "a ParamSet")
        return ParamSet(
            {**base.data, **self.data},
            {**base.type_codes, **self.type_codes},
            base.source,
            {**base.lines, **self.lines},
            {**{k: v for k, v in base.texts.items() if k not in self.data}, **self.texts},
        )

    # -- lookup ---------------------------------------------------------------------------------
    def value(self, name: str) -> ParamValue:
        """The value of board parameter ``name``: the set's value, else the firmware default."""
        if name in self.data:
            return self.data[name]
        return spec_of(name).default

    def int_value(self, name: str) -> int:
        """:meth:`value` of an int parameter."""
        return int(self.value(name))

    def float_value(self, name: str) -> float:
        """:meth:`value` of a float parameter."""
        return float(self.value(name))

    def type_code(self, name: str) -> int:
        """The MAVLink type code (6 or 9) this set holds ``name`` with."""
        return self.type_codes[name]

    def unknown_names(self) -> list[str]:
        """Names in this set that the board does not have (typos, pre-2.0 names)."""
        return [n for n in self.data if n not in SCHEMA]

    def where(self, name: str) -> str:
        """``file:line: NAME`` for messages about ``name`` where it came from the file, else
        ``NAME`` (a value set later, e.g. by ``--set``) or ``NAME (firmware default)``."""
        line = self.lines.get(name)
        if name not in self.data:
            return f"{name} (firmware default)"
        if self.source is None or line is None:
            return name
        return f"{self.source}:{line}: {name}"

    # -- Mapping protocol -----------------------------------------------------------------------
    def __getitem__(self, name: str) -> ParamValue:
        return self.data[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self.data)

    def __len__(self) -> int:
        return len(self.data)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ParamSet):
            return NotImplemented
        return dict(self.data) == dict(other.data) and dict(self.type_codes) == dict(
            other.type_codes
        )

    def __hash__(self) -> int:
        return hash(tuple(sorted(self.data.items())))

    def __repr__(self) -> str:
        src = f", source={self.source!r}" if self.source else ""
        return f"ParamSet({len(self)} parameters{src})"

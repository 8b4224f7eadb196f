"""What every command-log reader of :mod:`flightmix.logs._readers` is: a :class:`CommandReader`
yielding chunks; and the check that pyarrow (the ``arrow`` extra) is there for the formats that
need it.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from flightmix.errors import CommandFileError
from flightmix.logs._commands import CommandLog

__all__ = ["CommandReader", "have_pyarrow", "need_pyarrow"]


def have_pyarrow() -> bool:
    """True when pyarrow (the ``arrow`` extra) can be imported."""
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        return False
    return True


def need_pyarrow(source: str, kind: str) -> Any:
    try:
        import pyarrow
    except ImportError:
        raise CommandFileError(
            f"{source}: {kind} files need pyarrow: pip install 'flightmix[arrow]'"
        ) from None
    return pyarrow


class CommandReader:
    """Chunks of a command log; iterate it, then close it (or use it in a ``with`` block).

    Attributes
    ----------
    source : str
        The file name (``<stdin>`` for ``-``).
    columns : list of str
        The log's columns.
    """

    source: str
    columns: list[str]

    def __iter__(self) -> Iterator[CommandLog]:  # pragma: no cover - abstract
        raise NotImplementedError

    def fraction_done(self) -> float | None:
        """How much of the log has been read (0..1), if known."""
        return None

    def close(self) -> None:
        """Release the file."""

    def __enter__(self) -> CommandReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

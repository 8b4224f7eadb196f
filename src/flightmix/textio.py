"""Small text helpers shared by the file readers: reading a text file, clipping long text.

Every reader of a user file (parameter files, ``flightmix check``, airframe files) reports a file
it cannot read in one line, ``path: cannot read: reason``, raising its own
:class:`~flightmix.errors.FlightmixError` subclass; :func:`read_text` does that once for all.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Iterable

from flightmix.errors import FlightmixError, expect_type, located

__all__ = [
    "MAX_FILE_BYTES",
    "clip",
    "close_matches",
    "open_regular",
    "read_text",
    "stat_refusal",
]

#: The largest file :func:`read_text` reads (parameter files, airframes, scenarios and case files
#: are a few kB; logs stream and are not read this way).
MAX_FILE_BYTES = 4 * 1024 * 1024


def read_text(
    path: str | os.PathLike[str],
    error_type: type[FlightmixError],
    *,
    allow_empty: bool = False,
) -> tuple[str, str]:
    """Read the UTF-8 text file at ``path``, with one-line errors naming it.

    Only a regular file of at most :data:`MAX_FILE_BYTES` is read: a directory, a FIFO or a
    device (``/dev/zero``) is refused before anything is read, so nothing hangs or fills memory.

    Parameters
    ----------
    path
        The file to read. Messages name it as given.
    error_type
        The exception to raise when the file cannot be read.

    Returns
    -------
    tuple[str, str]
        ``(source, text)``: ``path`` as a string (for messages and results) and the contents.

    Raises
    ------
    FlightmixError
        An ``error_type`` with the message ``"path: cannot read: not UTF-8 text (byte N)"`` when
        the file is not UTF-8, or ``"path: cannot read: reason"`` when it cannot be opened or read
        (``reason`` is the system's, e.g. ``No such file or directory``);
        ``"path: cannot read: is a directory"``, ``"... not a regular file (a FIFO)"``,
        ``"... larger than 4 MB (N bytes)"``; and, unless ``allow_empty``, ``"path: the file is
        empty"`` for a file with nothing but white space.
    """
    expect_type(path, (str, os.PathLike), "path", "a file name (str or os.PathLike)")
    source = os.fspath(path)
    fd = open_regular(source, error_type)
    try:
        info = os.fstat(fd)
        if info.st_size > MAX_FILE_BYTES:
            raise error_type(located(source, None, _too_large(info.st_size)))
        chunks = []
        size = 0
        while size <= MAX_FILE_BYTES:
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > MAX_FILE_BYTES:
            raise error_type(located(source, None, _too_large(size)))
    except OSError as exc:
        raise error_type(located(source, None, f"cannot read: {_reason(exc)}")) from None
    finally:
        os.close(fd)
    data = b"".join(chunks)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error_type(
            located(source, None, f"cannot read: not UTF-8 text (byte {exc.start})")
        ) from None
    if not allow_empty and not text.strip():
        raise error_type(located(source, None, "the file is empty"))
    return source, text


def open_regular(source: str, error_type: type[FlightmixError], *, hint: str = "") -> int:
    """Open ``source`` for reading and return its descriptor, if it is a regular file.

    A directory, a FIFO, a device or a socket is refused before anything is read (a FIFO is
    opened without waiting for a writer), so no reader hangs or fills memory; so are a name with
    a NUL character and a name the system cannot open (the message says why, e.g. ``too many
    levels of symbolic links``). ``hint`` is added to the refusal of a file that is not regular.

    Raises
    ------
    FlightmixError
        An ``error_type`` with the message ``"source: cannot read: reason"``.
    """
    if "\x00" in source:
        raise error_type(
            located(source, None, "cannot read: the file name contains a NUL character")
        )
    try:
        fd = os.open(source, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise error_type(located(source, None, f"cannot read: {_reason(exc)}")) from None
    try:
        mode = os.fstat(fd).st_mode
    except OSError as exc:
        os.close(fd)
        raise error_type(located(source, None, f"cannot read: {_reason(exc)}")) from None
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise error_type(located(source, None, f"cannot read: {_kind(mode)}{hint}"))
    return fd


def stat_refusal(text: str) -> str | None:
    """Why the system refuses to look at the path ``text`` (a symbolic link loop, a file on the
    way, a name too long, a NUL character), or ``None`` when it exists or simply does not.

    >>> stat_refusal("/"), stat_refusal("/no/such/file")
    (None, None)
    """
    try:
        os.stat(text)
    except FileNotFoundError:
        return None
    except OSError as exc:
        return _reason(exc)
    except ValueError as exc:
        return str(exc)
    return None


def _reason(exc: OSError) -> str:
    if isinstance(exc, IsADirectoryError):
        return "is a directory"
    return str(exc.strerror or exc)


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "is a directory"
    if stat.S_ISFIFO(mode):
        return "not a regular file (a FIFO)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "not a regular file (a device)"
    if stat.S_ISSOCK(mode):
        return "not a regular file (a socket)"
    return "not a regular file"


def _too_large(size: int) -> str:
    limit = MAX_FILE_BYTES // (1024 * 1024)
    return (
        f"cannot read: larger than {limit} MB ({size} bytes; "
        f"flightmix reads files up to {limit} MB)"
    )


def clip(text: str, limit: int = 40) -> str:
    """``text`` cut to at most ``limit`` characters (ending in ``...``), for one-line messages.

    Parameters
    ----------
    text
        The text to show.
    limit
        The most characters to keep, the ``...`` included.

    Returns
    -------
    str
        ``text`` itself if it is short enough, else its first ``limit - 3`` characters and
        ``...``.

    Examples
    --------
    >>> clip("PRIMARY_MIXER")
    'PRIMARY_MIXER'
    >>> clip("x" * 50)
    'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...'
    """
    return text if len(text) <= limit else text[: limit - 3] + "..."


def close_matches(
    word: str,
    candidates: Iterable[str],
    *,
    n: int = 3,
    cutoff: float = 0.7,
    upper: bool = False,
) -> list[str]:
    """The candidates closest to ``word``, best first: the one "did you mean" helper of flightmix.

    Parameters
    ----------
    word
        What the user wrote.
    candidates
        The names that exist.
    n
        At most this many suggestions.
    cutoff
        Similarity (0..1, :class:`difflib.SequenceMatcher` ratio) below which a name is not
        suggested.
    upper
        Compare ``word`` in upper case (parameter names), and suggest the upper-case name alone
        when that is an exact match.

    Examples
    --------
    >>> close_matches("PRIMARY_MIXR", ["PRIMARY_MIXER", "SECONDARY_MIXER"])
    ['PRIMARY_MIXER']
    >>> close_matches("primary_mixer", ["PRIMARY_MIXER"], upper=True)
    ['PRIMARY_MIXER']
    >>> close_matches("zzz", ["PRIMARY_MIXER"])
    []
    """
    import difflib

    names = list(candidates)
    key = word.upper() if upper else word
    if upper and key != word and key in names:
        return [key]
    return difflib.get_close_matches(key, names, n=n, cutoff=cutoff)

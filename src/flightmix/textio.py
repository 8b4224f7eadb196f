"""Small text helpers shared by the file readers: reading a text file, clipping long text.

Every reader of a user file (parameter files, ``flightmix check``, airframe files, controller
cases) reports a file it cannot read in one line, ``path: cannot read: reason``, raising its own
:class:`~flightmix.errors.FlightmixError` subclass; :func:`read_text` and :class:`LineStream` do
that once for all.

Two kinds of file, two ways of reading:

- A file read whole by design (a parameter file, an airframe, a thrust or format conversion
  source: YAML or JSON whose meaning needs all of it) goes through :func:`read_text`, limited
  to :data:`MAX_FILE_BYTES` (4 MB; such files are a few kB, so the limit only stops a hostile
  or mistaken file before it fills memory).
- A log-like file, as long as the flight it records (controller cases, one JSON object per
  line), streams through :class:`LineStream`: no limit on the file, one line in memory at a time
  (at most :data:`MAX_LINE_BYTES`), a malformed line named by its number. Command logs stream
  through :mod:`flightmix.logs._readers` the same way; a scenario (YAML listing events) is fed to
  its parser a block at a time through :class:`TextStream`.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Iterable, Iterator
from types import TracebackType
from typing import Self

from flightmix.errors import FlightmixError, expect_type, located

__all__ = [
    "MAX_FILE_BYTES",
    "MAX_LINE_BYTES",
    "LineStream",
    "TextStream",
    "clip",
    "close_matches",
    "open_regular",
    "read_text",
    "stat_refusal",
]

#: The largest file :func:`read_text` reads: parameter and airframe files (and the other files
#: read whole, e.g. scenarios) are a few kB; logs stream (:class:`LineStream`) without a limit.
MAX_FILE_BYTES = 4 * 1024 * 1024
#: The longest line :class:`LineStream` takes (a controller case with expected records is about
#: 5 kB): a file with no line break, such as /dev/zero's output, is refused, not read whole.
MAX_LINE_BYTES = 16 * 1024 * 1024
#: Bytes read from the file at a time by :class:`LineStream`.
STREAM_BLOCK_BYTES = 1 << 20
#: What a whole-file reader's limit message says about the files read whole (``kind``).
WHOLE_FILES = "parameter and airframe files"


def read_text(
    path: str | os.PathLike[str],
    error_type: type[FlightmixError],
    *,
    allow_empty: bool = False,
    kind: str = WHOLE_FILES,
) -> tuple[str, str]:
    """Read the UTF-8 text file at ``path`` whole, with one-line errors naming it.

    Only a regular file of at most :data:`MAX_FILE_BYTES` (4 MB) is read: a directory, a FIFO or
    a device (``/dev/zero``) is refused before anything is read, so nothing hangs or fills
    memory. This is for files read whole by design (parameter and airframe files); a log-like
    file streams through :class:`LineStream` instead.

    Parameters
    ----------
    path
        The file to read. Messages name it as given.
    error_type
        The exception to raise when the file cannot be read.
    allow_empty
        Accept a file with nothing but white space.
    kind
        The kind of file, plural, for the size-limit message (default
        ``"parameter and airframe files"``).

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
        ``"... larger than 4 MB (N bytes); parameter and airframe files are read whole and
        limited to 4 MB; logs stream without a limit"``; and, unless ``allow_empty``,
        ``"path: the file is empty"`` for a file with nothing but white space.
    """
    expect_type(path, (str, os.PathLike), "path", "a file name (str or os.PathLike)")
    source = os.fspath(path)
    fd = open_regular(source, error_type)
    try:
        info = os.fstat(fd)
        if info.st_size > MAX_FILE_BYTES:
            raise error_type(located(source, None, _too_large(info.st_size, kind)))
        chunks = []
        size = 0
        while size <= MAX_FILE_BYTES:
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > MAX_FILE_BYTES:
            raise error_type(located(source, None, _too_large(size, kind)))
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


class _OpenFile:
    """A regular file opened for reading (:func:`open_regular`), released by :meth:`close` or
    at the end of a ``with`` block; ``source`` is its name."""

    def __init__(self, path: str | os.PathLike[str], error_type: type[FlightmixError]) -> None:
        expect_type(path, (str, os.PathLike), "path", "a file name (str or os.PathLike)")
        self.source = os.fspath(path)
        self._error_type = error_type
        self._fd: int | None = open_regular(self.source, error_type)

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def close(self) -> None:
        """Release the file (again: nothing)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def _fileno(self) -> int:
        if self._fd is None:
            raise self._error_type(located(self.source, None, "cannot read: the file is closed"))
        return self._fd


class LineStream(_OpenFile):
    """The lines of a UTF-8 text file, read a block at a time: for log-like files of any size.

    Iterating yields ``(number, line)`` for every line, blank ones included (``number`` counts
    from 1; ``line`` keeps no line break; a byte order mark at the start is dropped). Lines end
    at ``\\n`` (a ``\\r`` before it is dropped), so a JSON string holding U+2028 stays one line.

    Memory is bounded whatever the file's size: one block of :data:`STREAM_BLOCK_BYTES` (1 MB)
    plus the line being read, itself at most ``max_line_bytes`` (default :data:`MAX_LINE_BYTES`,
    16 MB); a longer line is refused. Use it in a ``with`` block (or call :meth:`close`).

    Parameters
    ----------
    path
        The file to read; only a regular file (a FIFO or a device is refused at once, as by
        :func:`open_regular`). Messages name it as given.
    error_type
        The exception to raise when the file cannot be read.
    what
        What one line holds, for the message refusing a long line (e.g. ``"one case per line"``).
    max_line_bytes
        The longest line taken, in bytes.
    block_bytes
        Bytes read at a time.

    Raises
    ------
    FlightmixError
        An ``error_type``: ``"path: cannot read: reason"`` when the file cannot be opened or
        read; ``"path:N: cannot read: not UTF-8 text (byte K of the line)"``; ``"path:N: a line
        longer than 16 MB (what)"``.

    Examples
    --------
    >>> import tempfile, os
    >>> from flightmix.errors import ControllerInputError
    >>> with tempfile.TemporaryDirectory() as d:
    ...     name = os.path.join(d, "c.jsonl")
    ...     with open(name, "wb") as f:
    ...         _ = f.write(b'{"a": 1}\\r\\n\\n{"b": 2}')
    ...     with LineStream(name, ControllerInputError) as lines:
    ...         list(lines)
    [(1, '{"a": 1}'), (2, ''), (3, '{"b": 2}')]
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        error_type: type[FlightmixError],
        *,
        what: str = "one record per line",
        max_line_bytes: int = MAX_LINE_BYTES,
        block_bytes: int = STREAM_BLOCK_BYTES,
    ) -> None:
        super().__init__(path, error_type)
        self._what = what
        self._max_line = max(1, max_line_bytes)
        self._block = max(1, block_bytes)
        #: Bytes read from the file so far.
        self.bytes_read = 0

    def _read(self) -> bytes:
        if self._fd is None:
            return b""
        try:
            chunk = os.read(self._fd, self._block)
        except OSError as exc:
            raise self._error_type(
                located(self.source, None, f"cannot read: {_reason(exc)}")
            ) from None
        self.bytes_read += len(chunk)
        return chunk

    def _line(self, data: bytes | bytearray, number: int) -> str:
        if data.endswith(b"\r"):
            data = data[:-1]
        try:
            return data.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise self._error_type(
                located(
                    self.source,
                    number,
                    f"cannot read: not UTF-8 text (byte {exc.start} of the line)",
                )
            ) from None

    def _too_long(self, number: int) -> FlightmixError:
        limit = self._max_line / (1024 * 1024)
        shown = f"{limit:g} MB" if limit >= 1 else f"{self._max_line} bytes"
        return self._error_type(
            located(self.source, number, f"a line longer than {shown} ({self._what})")
        )

    def __iter__(self) -> Iterator[tuple[int, str]]:
        pending = bytearray()
        number = 0
        first = True
        while True:
            chunk = self._read()
            if not chunk:
                break
            if first:
                first = False
                if chunk.startswith(b"\xef\xbb\xbf"):
                    chunk = chunk[3:]
            start = 0
            search = len(pending)  # pending has no line break
            pending += chunk
            while True:
                cut = pending.find(b"\n", max(start, search))
                if cut < 0:
                    break
                number += 1
                if cut - start > self._max_line:
                    raise self._too_long(number)
                yield number, self._line(pending[start:cut], number)
                start = cut + 1
            del pending[:start]
            if len(pending) > self._max_line:
                raise self._too_long(number + 1)
        if pending:
            yield number + 1, self._line(pending, number + 1)


class TextStream(_OpenFile):
    """A UTF-8 text file as a read-only file object whose :meth:`read` returns text a block at a
    time: for a parser that takes a stream (PyYAML), so the file is never held whole.

    Decoding is incremental: memory is one block (at most :data:`STREAM_BLOCK_BYTES`, 1 MB),
    whatever the file's size. Use it in a ``with`` block (or call :meth:`close`).

    Parameters
    ----------
    path
        The file; only a regular file (a FIFO or a device is refused at once, as by
        :func:`open_regular`). Messages name it as given.
    error_type
        The exception to raise when the file cannot be read.

    Attributes
    ----------
    source, name : str
        ``path`` as a string (``name``: what PyYAML's messages call the stream).
    size : int
        The file's size in bytes when opened.
    bytes_read : int
        Bytes read so far.
    blank : bool
        True while everything read so far is white space.

    Raises
    ------
    FlightmixError
        An ``error_type``: ``"path: cannot read: reason"``, or ``"path: cannot read: not UTF-8
        text (byte N)"`` (``N`` counted from the start of the file) from :meth:`read`.

    Examples
    --------
    >>> import tempfile, os
    >>> from flightmix.errors import ScenarioError
    >>> with tempfile.TemporaryDirectory() as d:
    ...     name = os.path.join(d, "s.yaml")
    ...     with open(name, "wb") as f:
    ...         _ = f.write("name: caf\\u00e9\\n".encode())
    ...     with TextStream(name, ScenarioError) as f:
    ...         [f.read(9), f.read(9), f.read(9)]
    ['name: caf', '\u00e9\\n', '']
    """

    def __init__(self, path: str | os.PathLike[str], error_type: type[FlightmixError]) -> None:
        import codecs

        super().__init__(path, error_type)
        self.name = self.source
        try:
            self.size = os.fstat(self._fileno()).st_size
        except OSError as exc:  # pragma: no cover - fstat of an open regular file
            self.close()
            raise error_type(located(self.source, None, f"cannot read: {_reason(exc)}")) from None
        self._decoder = codecs.getincrementaldecoder("utf-8")()
        self.bytes_read = 0
        self.blank = True

    def read(self, size: int = -1) -> str:
        """The next text of at most ``size`` bytes of the file (a block for ``size < 0``);
        ``""`` at the end."""
        if self._fd is None:
            return ""
        want = STREAM_BLOCK_BYTES if size < 0 else max(1, min(size, STREAM_BLOCK_BYTES))
        text = ""
        while not text:
            try:
                chunk = os.read(self._fd, want)
            except OSError as exc:
                raise self._error_type(
                    located(self.source, None, f"cannot read: {_reason(exc)}")
                ) from None
            held = len(self._decoder.getstate()[0])
            try:
                text = self._decoder.decode(chunk, final=not chunk)
            except UnicodeDecodeError as exc:
                at = self.bytes_read - held + exc.start
                raise self._error_type(
                    located(self.source, None, f"cannot read: not UTF-8 text (byte {at})")
                ) from None
            self.bytes_read += len(chunk)
            if not chunk:
                break
        if self.blank and text.strip():
            self.blank = False
        return text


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


def _too_large(size: int, kind: str) -> str:
    limit = MAX_FILE_BYTES // (1024 * 1024)
    return (
        f"cannot read: larger than {limit} MB ({size} bytes); {kind} are read whole and "
        f"limited to {limit} MB; logs stream without a limit"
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

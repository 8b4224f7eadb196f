"""Atomic text output: a file is either left as it was or replaced by the complete new text.

Every file flightmix writes (parameter files, CSV results) goes through
:func:`write_text_atomic`, so an interrupted run never leaves a half-written file behind and an
existing file is only replaced when the caller asked for it (``--force`` on the command line).
"""

from __future__ import annotations

import contextlib
import os
import secrets
import stat
from collections.abc import Iterator
from typing import BinaryIO, TextIO

from flightmix.errors import OutputExistsError, OutputPathError, OutputWriteError, expect_type

__all__ = ["atomic_binary_output", "atomic_output", "write_bytes_atomic", "write_text_atomic"]

_TEMP_ATTEMPTS = 100
#: How an :class:`OutputExistsError` of the library says what to do; the command line says
#: ``use --force to overwrite`` instead.
FORCE_HINT = "pass force=True to overwrite"


def write_text_atomic(path: str | os.PathLike[str], text: str, *, force: bool = False) -> None:
    """Write ``text`` (UTF-8, line endings as given) to ``path`` atomically.

    The text goes to a new temporary file in the same directory as ``path``, is flushed and
    fsynced, and is then moved over ``path`` with :func:`os.replace`. Readers see either the old
    file or the complete new one. On any failure the temporary file is removed and ``path`` is
    untouched.

    Parameters
    ----------
    path
        The file to write. Its directory must exist.
    text
        The complete contents. Written as UTF-8; ``"\\n"`` is not translated on any platform.
    force
        Replace ``path`` if it exists. Without it an existing ``path`` (a file, a directory or a
        symbolic link, even a dangling one) is refused, also when it appears while writing. A
        replaced file keeps its permission bits; a symbolic link is replaced, not followed.

    Raises
    ------
    OutputExistsError
        ``path`` exists and ``force`` is false; the message is
        ``"<path>: exists; pass force=True to overwrite"`` (the command line says
        ``use --force``).
    OSError
        The directory is missing or not writable, the disk is full, ``path`` is a directory, ...

    Examples
    --------
    >>> import pathlib, tempfile
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "out.txt"
    >>> write_text_atomic(target, "one\\n")
    >>> write_text_atomic(target, "two\\n")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    flightmix.errors.OutputExistsError: ...out.txt: exists; pass force=True to overwrite
    >>> write_text_atomic(target, "two\\n", force=True)
    >>> target.read_text()
    'two\\n'
    """
    with atomic_output(path, force=force) as f:
        f.write(text)


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike[str], *, force: bool = False) -> Iterator[TextIO]:
    """A text file to stream into that replaces ``path`` atomically when the block ends.

    The same guarantees as :func:`write_text_atomic` (which uses it), for output too large to
    build in memory first (batch CSV results). If the block raises, ``path`` is untouched.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "out.csv"
    >>> with atomic_output(target) as f:
    ...     _ = f.write("a,b")
    >>> target.read_text()
    'a,b'
    """
    with (
        _atomic_replace(path, force=force) as tmp,
        open(tmp, "w", encoding="utf-8", newline="") as f,
    ):
        yield f
        f.flush()
        os.fsync(f.fileno())


@contextlib.contextmanager
def atomic_binary_output(
    path: str | os.PathLike[str], *, force: bool = False
) -> Iterator[BinaryIO]:
    """The binary twin of :func:`atomic_output`: a seekable file to stream bytes into that
    replaces ``path`` atomically when the block ends (batch outputs in CSV, Parquet, Arrow,
    npy). If the block raises (also ``KeyboardInterrupt``), ``path`` is untouched and the
    temporary file is removed.
    """
    with _atomic_replace(path, force=force) as tmp, open(tmp, "w+b") as f:
        yield f
        f.flush()
        os.fsync(f.fileno())


def write_bytes_atomic(path: str | os.PathLike[str], data: bytes, *, force: bool = False) -> None:
    """Write ``data`` to ``path`` atomically: the binary twin of :func:`write_text_atomic`.

    Same guarantees (temporary file in the same directory, fsync, atomic move, refusal to
    overwrite without ``force``); used for pictures (PNG, SVG).

    Raises
    ------
    OutputExistsError
        ``path`` exists and ``force`` is false.
    OSError
        As for :func:`write_text_atomic`.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "out.bin"
    >>> write_bytes_atomic(target, b"\\x89PNG")
    >>> target.read_bytes()
    b'\\x89PNG'
    """
    with _atomic_replace(path, force=force) as tmp, open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())


@contextlib.contextmanager
def _atomic_replace(path: str | os.PathLike[str], *, force: bool) -> Iterator[str]:
    """A new temporary file next to ``path``, moved over ``path`` when the block ends.

    The shared body of :func:`atomic_output` and :func:`write_bytes_atomic`: the caller opens
    the yielded path, writes, flushes and fsyncs it (and closes it) inside the block. If the
    block raises, the temporary file is removed and ``path`` is untouched.
    """
    expect_type(path, (str, os.PathLike), "path", "a file name (str or os.PathLike)")
    target = os.fspath(path)
    if not isinstance(target, str):
        raise OutputPathError(f"{target!r}: give the output file name as text, not bytes")
    if not target:
        raise OutputPathError("the output file name is empty")
    if "\x00" in target:
        raise OutputPathError(f"{target}: the output file name contains a NUL character")
    if os.path.isdir(target):
        raise OutputPathError(f"{target}: is a directory; give the name of a file to write")
    if not force and os.path.lexists(target):
        raise _exists(target)
    if force and os.path.exists(target) and not os.path.isfile(target):
        raise OutputPathError(f"{target}: not a regular file; refusing to replace it")
    directory = os.path.dirname(os.path.abspath(target))
    anonymous = _anonymous_temp(directory)
    if anonymous is not None:
        with _anonymous_replace(anonymous, target, directory, force=force) as tmp:
            yield tmp
        _fsync_directory(directory)
        return
    try:
        tmp = _create_temp(directory, os.path.basename(target))
    except OSError as exc:
        raise OutputWriteError(exc.errno, exc.strerror, target) from None
    try:
        yield tmp
        _refuse_if_interrupted()
        try:
            if force:
                _keep_mode(target, tmp)
                os.replace(tmp, target)
            else:
                _move_no_clobber(tmp, target)
        except OutputExistsError:
            raise
        except OSError as exc:  # name the target, not the temporary file
            raise OutputWriteError(exc.errno, exc.strerror, target) from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_directory(directory)


def _refuse_if_interrupted() -> None:
    """Raise :class:`KeyboardInterrupt` if Ctrl-C came while the output was being written but
    was swallowed on the way (a KeyboardInterrupt raised inside a native callback is only
    printed): the SIGINT handler then says so with a true ``pending`` attribute (the command
    line's handler does). Called just before an output is put in place."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return
    if getattr(signal.getsignal(signal.SIGINT), "pending", False):
        raise KeyboardInterrupt


def _anonymous_temp(directory: str) -> int | None:
    """A descriptor of a new file without a name in ``directory`` (Linux ``O_TMPFILE``), or
    ``None`` where the system or the file system has none. A process killed while writing it
    leaves nothing behind: the file disappears with its last descriptor."""
    flag = getattr(os, "O_TMPFILE", None)
    if flag is None or not os.path.isdir("/proc/self/fd"):
        return None
    try:
        return os.open(directory, flag | os.O_WRONLY, 0o666)
    except OSError:
        return None  # not supported here (or the directory is missing: the named path says so)


@contextlib.contextmanager
def _anonymous_replace(fd: int, target: str, directory: str, *, force: bool) -> Iterator[str]:
    """Yield a path that opens the nameless file ``fd``; then give it the name ``target``."""
    tmp = f"/proc/self/fd/{fd}"
    try:
        yield tmp
        _refuse_if_interrupted()
        try:
            if not force:
                try:
                    _link_file(tmp, target)  # fails atomically if the target exists
                except FileExistsError:
                    raise _exists(target) from None
                return
            _keep_mode(target, tmp)
            named = _link_named(tmp, directory, os.path.basename(target))
            try:
                os.replace(named, target)
            except BaseException:
                with contextlib.suppress(OSError):
                    os.unlink(named)
                raise
        except OutputExistsError:
            raise
        except OSError as exc:  # name the target, not the temporary file
            raise OutputWriteError(exc.errno, exc.strerror, target) from None
    finally:
        os.close(fd)


def _link_named(tmp: str, directory: str, base: str) -> str:
    """Give the nameless file at ``tmp`` a new hidden name next to the target (just before it
    is renamed over the target, complete)."""
    for _ in range(_TEMP_ATTEMPTS):
        named = os.path.join(directory, f".{base}.{secrets.token_hex(4)}.tmp")
        try:
            _link_file(tmp, named)
        except FileExistsError:
            continue
        return named
    raise FileExistsError(f"{directory}: cannot create a temporary file")  # pragma: no cover


def _link_file(proc_path: str, name: str) -> None:
    """Hard-link the file that ``/proc/self/fd/N`` opens as ``name`` (``linkat`` following the
    link: ``os.link`` without a directory descriptor would link the /proc entry itself)."""
    folder = os.open(os.path.dirname(os.path.abspath(name)), os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.link(proc_path, os.path.basename(name), dst_dir_fd=folder, follow_symlinks=True)
    finally:
        os.close(folder)


def _exists(target: str) -> OutputExistsError:
    return OutputExistsError(f"{target}: exists; {FORCE_HINT}")


def _create_temp(directory: str, base: str) -> str:
    """Create an empty, new temporary file next to the target; return its path.

    ``os.open`` with mode 0o666 lets the umask decide the permissions, as for any new file
    (``tempfile.mkstemp`` would make the output private, 0o600).
    """
    for _ in range(_TEMP_ATTEMPTS):
        tmp = os.path.join(directory, f".{base}.{secrets.token_hex(4)}.tmp")
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        os.close(fd)
        return tmp
    raise FileExistsError(f"{directory}: cannot create a temporary file")  # pragma: no cover


def _keep_mode(target: str, tmp: str) -> None:
    """Give ``tmp`` the permission bits of the regular file it is about to replace."""
    try:
        st = os.lstat(target)
    except OSError:
        return
    if stat.S_ISREG(st.st_mode):
        with contextlib.suppress(OSError):
            os.chmod(tmp, stat.S_IMODE(st.st_mode))


def _move_no_clobber(tmp: str, target: str) -> None:
    """Move ``tmp`` to ``target``, refusing if ``target`` exists (also if it appeared just now).

    A hard link fails atomically when the target exists. Where the file system has no hard links,
    fall back to checking and replacing (a small window in which a new file could be replaced).
    """
    try:
        os.link(tmp, target)
    except FileExistsError:
        raise _exists(target) from None
    except OSError:
        if os.path.lexists(target):
            raise _exists(target) from None
        os.replace(tmp, target)
        return
    os.unlink(tmp)


def _fsync_directory(directory: str) -> None:
    """Make the rename itself durable where the platform allows (POSIX); best effort."""
    flags = getattr(os, "O_DIRECTORY", None)
    if flags is None:  # pragma: no cover - Windows
        return
    try:
        fd = os.open(directory, os.O_RDONLY | flags)
    except OSError:  # pragma: no cover
        return
    try:
        with contextlib.suppress(OSError):
            os.fsync(fd)
    finally:
        os.close(fd)

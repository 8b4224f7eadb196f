"""Tests of flightmix.atomic.write_text_atomic."""

from __future__ import annotations

import errno
import os
import pathlib
import stat
import sys

import pytest

from flightmix.atomic import write_text_atomic
from flightmix.errors import FlightmixError, OutputExistsError

POSIX = pytest.mark.skipif(sys.platform == "win32", reason="POSIX permissions and symlinks")


def _names(directory: pathlib.Path) -> list[str]:
    return sorted(os.listdir(directory))


def test_writes_new_file_exactly(tmp_path: pathlib.Path) -> None:
    target = tmp_path / "out.txt"
    text = "a,b\nµ,1\r\nlast line without newline"
    write_text_atomic(target, text)
    assert target.read_bytes() == text.encode("utf-8")
    assert _names(tmp_path) == ["out.txt"]


def test_accepts_str_path(tmp_path: pathlib.Path) -> None:
    target = tmp_path / "out.txt"
    write_text_atomic(str(target), "x\n")
    assert target.read_text(encoding="utf-8") == "x\n"


def test_refuses_existing_file_without_force(tmp_path: pathlib.Path) -> None:
    target = tmp_path / "out.txt"
    target.write_text("old\n", encoding="utf-8")
    with pytest.raises(OutputExistsError) as info:
        write_text_atomic(target, "new\n")
    assert str(info.value) == f"{target}: exists; pass force=True to overwrite"
    assert isinstance(info.value, FlightmixError)
    assert target.read_text(encoding="utf-8") == "old\n"
    assert _names(tmp_path) == ["out.txt"]


def test_force_overwrites(tmp_path: pathlib.Path) -> None:
    target = tmp_path / "out.txt"
    target.write_text("old contents that are longer\n", encoding="utf-8")
    write_text_atomic(target, "new\n", force=True)
    assert target.read_text(encoding="utf-8") == "new\n"
    assert _names(tmp_path) == ["out.txt"]


def test_force_on_missing_file_writes_it(tmp_path: pathlib.Path) -> None:
    target = tmp_path / "out.txt"
    write_text_atomic(target, "new\n", force=True)
    assert target.read_text(encoding="utf-8") == "new\n"


def test_missing_directory_raises_oserror_and_creates_nothing(tmp_path: pathlib.Path) -> None:
    from flightmix.errors import FlightmixError, OutputWriteError

    with pytest.raises(OutputWriteError) as info:
        write_text_atomic(tmp_path / "no" / "out.txt", "x\n")
    assert isinstance(info.value, OSError) and isinstance(info.value, FlightmixError)
    assert info.value.errno == errno.ENOENT and info.value.filename == str(
        tmp_path / "no" / "out.txt"
    )
    assert str(info.value).endswith("out.txt: cannot write: No such file or directory")
    assert _names(tmp_path) == []


def test_failure_while_writing_removes_temp_and_keeps_old_file(
    tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "out.txt"
    target.write_text("old\n", encoding="utf-8")

    def broken_fsync(fd: int) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", broken_fsync)
    with pytest.raises(OSError, match="No space left"):
        write_text_atomic(target, "new\n", force=True)
    assert target.read_text(encoding="utf-8") == "old\n"
    assert _names(tmp_path) == ["out.txt"]


def test_interrupt_while_writing_removes_temp(
    tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "out.txt"

    def interrupted(fd: int) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "fsync", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_text_atomic(target, "new\n")
    assert _names(tmp_path) == []


def test_failing_replace_removes_temp(
    tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "out.txt"
    target.write_text("old\n", encoding="utf-8")

    def broken_replace(src: str, dst: str) -> None:
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError) as info:  # an OutputWriteError naming the target
        write_text_atomic(target, "new\n", force=True)
    assert info.value.errno == errno.EACCES and info.value.filename == str(target)
    assert target.read_text(encoding="utf-8") == "old\n"
    assert _names(tmp_path) == ["out.txt"]


def test_file_appearing_while_writing_is_not_replaced(
    tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "out.txt"
    real_fsync = os.fsync

    def someone_else_writes(fd: int) -> None:
        if not target.exists():
            target.write_text("theirs\n", encoding="utf-8")
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", someone_else_writes)
    with pytest.raises(OutputExistsError):
        write_text_atomic(target, "mine\n")
    assert target.read_text(encoding="utf-8") == "theirs\n"
    assert _names(tmp_path) == ["out.txt"]


def test_directory_target_is_refused(tmp_path: pathlib.Path) -> None:
    (tmp_path / "d").mkdir()
    for force in (False, True):  # "is a directory" at once, not "exists; use --force"
        with pytest.raises(FlightmixError, match="d: is a directory; give the name of a file"):
            write_text_atomic(tmp_path / "d", "x\n", force=force)
    assert _names(tmp_path) == ["d"]
    assert _names(tmp_path / "d") == []


@POSIX
def test_dangling_symlink_counts_as_existing(tmp_path: pathlib.Path) -> None:
    link = tmp_path / "out.txt"
    link.symlink_to(tmp_path / "nowhere")
    with pytest.raises(OutputExistsError):
        write_text_atomic(link, "x\n")
    assert link.is_symlink()


@POSIX
def test_new_file_gets_umask_permissions_not_private(tmp_path: pathlib.Path) -> None:
    old = os.umask(0o022)
    try:
        write_text_atomic(tmp_path / "out.txt", "x\n")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "out.txt").stat().st_mode) == 0o644


@POSIX
def test_overwrite_keeps_permissions(tmp_path: pathlib.Path) -> None:
    target = tmp_path / "out.sh"
    target.write_text("old\n", encoding="utf-8")
    target.chmod(0o750)
    write_text_atomic(target, "new\n", force=True)
    assert stat.S_IMODE(target.stat().st_mode) == 0o750
    assert target.read_text(encoding="utf-8") == "new\n"


def test_review_refuses_non_regular_targets_and_names_the_target(tmp_path: pathlib.Path) -> None:
    import os

    from flightmix.errors import OutputPathError

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(OutputPathError, match="not a regular file"):
        write_text_atomic(fifo, "x", force=True)
    assert fifo.is_fifo()
    folder = tmp_path / "adir.yaml"
    folder.mkdir()
    with pytest.raises(OutputPathError, match="is a directory"):
        write_text_atomic(folder, "x", force=True)
    with pytest.raises(OSError) as info:
        write_text_atomic(tmp_path / "missing" / "x.csv", "x")
    assert info.value.filename == str(tmp_path / "missing" / "x.csv")
    with pytest.raises(OutputPathError, match="empty"):
        write_text_atomic("", "x")
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == []

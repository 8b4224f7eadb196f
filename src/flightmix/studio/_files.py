"""The studio's files: paths inside the directory it was started in (DIR), and nothing else.

A path the page names is relative to DIR. Refused: an absolute path, a ``..`` part, a NUL
byte, a backslash, and anything whose real path (symlinks followed) leaves the real path of DIR
(:class:`~flightmix.errors.StudioPathError`, HTTP 403). Saving writes atomically
(:mod:`flightmix.atomic`) and never replaces an existing file unless asked
(:class:`~flightmix.errors.OutputExistsError`, HTTP 409).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import yaml

from flightmix.atomic import write_text_atomic
from flightmix.errors import OutputExistsError, StudioFileMissingError, StudioPathError, one_line
from flightmix.textio import MAX_FILE_BYTES

#: What a file in DIR looks like, sniffed cheaply.
FileKind = Literal["airframe", "params", "scenario", "other"]
#: The names the studio saves and lists.
YAML_SUFFIXES = (".yaml", ".yml")
#: At most this many files are listed.
MAX_LISTED = 200
#: How many bytes of a file are read to tell its kind.
SNIFF_BYTES = 4096


@dataclass(frozen=True)
class StudioDir:
    """The directory the studio opens and saves files in.

    Attributes
    ----------
    root
        DIR as given (an existing directory).
    """

    root: Path

    @property
    def real(self) -> Path:
        """DIR with every symlink resolved."""
        return Path(os.path.realpath(self.root))

    def resolve(self, relative: object, *, yaml_only: bool = False) -> Path:
        """The file ``relative`` names inside DIR (it need not exist).

        Raises
        ------
        StudioPathError
            Not a relative path inside DIR (absolute, ``..``, NUL, a symlink out), or with
            ``yaml_only`` not a ``.yaml``/``.yml`` name.
        """
        if not isinstance(relative, str) or not relative.strip():
            raise StudioPathError("path: expected a file name relative to the studio's folder")
        shown = one_line(relative)
        if "\x00" in relative or "\\" in relative:
            raise StudioPathError(f"path {shown!r}: not a plain file name")
        if relative.startswith("/") or os.path.isabs(relative) or relative.startswith("~"):
            raise StudioPathError(
                f"path {shown!r}: absolute paths are refused; give a name inside the folder"
            )
        parts = Path(relative).parts
        if ".." in parts:
            raise StudioPathError(f"path {shown!r}: '..' is refused; give a name inside the folder")
        if yaml_only and not relative.lower().endswith(YAML_SUFFIXES):
            raise StudioPathError(
                f"path {shown!r}: the studio opens and saves .yaml or .yml files only"
            )
        real_root = self.real
        target = Path(os.path.realpath(real_root / relative))
        if target != real_root and real_root not in target.parents:
            raise StudioPathError(f"path {shown!r}: leaves the studio's folder (a symlink out)")
        return real_root / relative

    def read(self, relative: object) -> tuple[str, str, FileKind]:
        """``(path, text, kind)`` of the file ``relative`` names.

        Raises
        ------
        StudioPathError
            See :meth:`resolve` (only ``.yaml``/``.yml`` names).
        StudioFileMissingError
            No such file.
        """
        path = self.resolve(relative, yaml_only=True)
        shown = one_line(str(relative))
        if not path.is_file():
            raise StudioFileMissingError(f"{shown}: no such file")
        if path.stat().st_size > MAX_FILE_BYTES:
            raise StudioPathError(f"{shown}: larger than {MAX_FILE_BYTES // 1_000_000} MB")
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            raise StudioPathError(f"{shown}: not UTF-8 text") from None
        return str(relative), text, kind_of_text(text)

    def save(self, relative: object, text: str, *, overwrite: bool = False) -> str:
        """Write ``text`` to the file ``relative`` names, atomically; returns the path as given.

        Raises
        ------
        StudioPathError
            See :meth:`resolve` (only ``.yaml``/``.yml`` names).
        OutputExistsError
            The file exists and ``overwrite`` is false.
        """
        path = self.resolve(relative, yaml_only=True)
        shown = one_line(str(relative))
        if not path.parent.is_dir():
            raise StudioPathError(f"path {shown!r}: its folder does not exist")
        if os.path.lexists(path) and not overwrite:
            raise OutputExistsError(f"{shown}: exists; save with overwrite to replace it")
        try:
            write_text_atomic(path, text, force=overwrite)
        except OutputExistsError:
            raise OutputExistsError(f"{shown}: exists; save with overwrite to replace it") from None
        return str(relative)

    def listing(self) -> list[dict[str, str]]:
        """The YAML files of DIR and of its folders one level down (at most
        :data:`MAX_LISTED`), each ``{"path", "kind"}``, sorted by path."""
        real_root = self.real
        found: list[dict[str, str]] = []
        for path in sorted(_yaml_files(real_root)):
            if len(found) >= MAX_LISTED:
                break
            target = Path(os.path.realpath(path))
            if real_root not in target.parents:
                continue  # a symlink out of DIR is not offered
            found.append({"path": path.relative_to(real_root).as_posix(), "kind": _sniff(path)})
        return found


def _yaml_files(root: Path) -> list[Path]:
    out: list[Path] = []
    try:
        entries = list(root.iterdir())
    except OSError:
        return out
    for entry in entries:
        if entry.name.startswith("."):
            continue
        if entry.is_file() and entry.name.lower().endswith(YAML_SUFFIXES):
            out.append(entry)
        elif entry.is_dir() and not entry.is_symlink():
            try:
                out.extend(
                    e
                    for e in entry.iterdir()
                    if e.is_file()
                    and not e.name.startswith(".")
                    and e.name.lower().endswith(YAML_SUFFIXES)
                )
            except OSError:
                continue
        if len(out) > 4 * MAX_LISTED:
            break
    return out


def _sniff(path: Path) -> FileKind:
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            head = f.read(SNIFF_BYTES)
    except OSError:
        return "other"
    return kind_of_text(head)


def kind_of_text(text: str) -> FileKind:
    """What a file's first lines say it is: an airframe file (``flightmix_airframe``, or
    ``rotors``/``mass_kg`` keys), a parameter file (a list of ``name``/``type``/``value``
    entries), a scenario (``duration_s`` or ``events`` keys), or other.

    >>> kind_of_text("- {name: PRIMARY_MIXER, type: 6, value: 11}")
    'params'
    >>> kind_of_text("flightmix_airframe: 1\\nname: x")
    'airframe'
    """
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        return "other"
    first = lines[0].lstrip()
    if first.startswith(("-", "[")):
        return "params" if "name" in text and "value" in text else "other"
    keys = {ln.split(":", 1)[0].strip() for ln in lines if ":" in ln and not ln[0].isspace()}
    if "flightmix_airframe" in keys or {"rotors", "mass_kg"} <= keys or "num_motors" in keys:
        return "airframe"
    if keys & {"duration_s", "events", "scenario"}:
        return "scenario"
    return "other"


def parsed_yaml(text: str) -> object:
    """``text`` parsed as plain YAML (for the example airframes as JSON objects)."""
    return yaml.safe_load(text)

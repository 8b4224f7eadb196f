"""What the subcommands of ``flightmix`` share: the one-line argument errors, the mixer argument
(canned name, id or parameter file), ``--set``, JSON output and the warning lines.

Imports only the standard library and light flightmix modules at the top; the library (numpy,
numba) is imported inside the functions that use it, so building the parser stays fast.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import threading
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, NoReturn, TextIO

from flightmix.errors import EXIT_BAD_INPUT, MixerError, ParamError, one_line
from flightmix.params import CANNED_NAMES, CUSTOM_MIXER_ID

if TYPE_CHECKING:  # pragma: no cover
    from flightmix.firmware import MixerTable
    from flightmix.params import ParamSet

__all__ = [
    "MIXER_HELP",
    "ArgumentParser",
    "CompileNotes",
    "dumps_json",
    "fail",
    "is_canned",
    "one_line",
    "parse_sets",
    "print_json",
    "report",
    "resolve_params",
    "secondary_of",
    "table_of",
]

#: The help of every argument that names a mixer.
MIXER_HELP = f"a canned mixer ({', '.join(CANNED_NAMES)}), a canned id 0..10, or a parameter file"


class ArgumentParser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line and exits 2."""

    def _get_values(self, action: argparse.Action, arg_strings: list[str]) -> Any:
        # ``--mixer=--``: argparse of Python < 3.12 drops the "--" and hands the action an
        # empty list; keep it as the option's text, which the option then refuses or takes.
        if action.option_strings and action.nargs is None and arg_strings == ["--"]:
            value = self._get_value(action, "--")
            self._check_value(action, value)
            return value
        return super()._get_values(action, arg_strings)

    def error(self, message: str) -> NoReturn:
        where = self.prog.partition(" ")[2]
        prefix = f"{where}: " if where else ""
        self.exit(EXIT_BAD_INPUT, f"flightmix: error: {one_line(prefix + message)} (see --help)\n")


def fail(message: str) -> int:
    """Print ``flightmix: error: message`` on stderr (as :func:`one_line`); return the bad-input
    exit code."""
    print(f"flightmix: error: {one_line(message)}", file=sys.stderr)
    return EXIT_BAD_INPUT


def report(warnings: Sequence[str], errors: Sequence[str]) -> None:
    """Print the firmware's warnings and errors on stderr, one line each."""
    for w in warnings:
        print(f"flightmix: warning: {w}", file=sys.stderr)
    for e in errors:
        print(f"flightmix: firmware error: {e}", file=sys.stderr)


# -- the mixer argument ---------------------------------------------------------------------------
def _is_file_argument(text: str) -> bool:
    return os.path.sep in text or text.endswith((".yaml", ".yml")) or os.path.exists(text)


def is_canned(text: str) -> bool:
    """Whether ``text`` names a canned mixer (name or id); a file name gives ``False``.

    Raises :class:`~flightmix.errors.MixerError` for text that is neither.
    """
    from flightmix.firmware import canned_id

    try:
        canned_id(text)
    except MixerError:
        if _is_file_argument(text):
            return False
        raise
    return True


def resolve_params(mixer: str | None, params_file: str | None, sets: Sequence[str]) -> ParamSet:
    """The parameter set named by ``--params``/``--mixer``/``--set`` on the command line.

    ``--params FILE`` alone: the file. ``--mixer MIXER`` alone: a canned mixer (with FIXED_WING
    and RC_F_AXIS to match) or a parameter file. Both: the file with PRIMARY_MIXER set to the
    canned id, or to 11 for ``custom``. ``--set`` applies last.
    """
    from flightmix.firmware import canned_id, mode_params
    from flightmix.params import ParamSet, load_params

    if params_file is not None:
        params = load_params(params_file)
        if mixer is not None:
            if mixer.strip().lower() in ("11", "custom"):
                mixer_id = CUSTOM_MIXER_ID
            elif is_canned(mixer):
                mixer_id = canned_id(mixer)
            else:
                raise MixerError(
                    f"--mixer {mixer!r} with --params: give a canned mixer name, an id 0..11 or "
                    "custom (to use another file, give it as --params)"
                )
            params = params.updated({"PRIMARY_MIXER": mixer_id, **mode_params(mixer_id)})
    elif mixer is not None and not is_canned(mixer):
        params = load_params(mixer)
    elif mixer is not None:
        mid = canned_id(mixer)
        params = ParamSet.empty().updated({"PRIMARY_MIXER": mid, **mode_params(mid)})
    else:
        params = ParamSet.empty()
    return params.updated(parse_sets(sets)) if sets else params


def parse_sets(sets: Sequence[str]) -> dict[str, str]:
    """``NAME=VALUE`` strings as a mapping (values are parsed later by each parameter's type).

    >>> parse_sets(["RC_F_AXIS = 0"])
    {'RC_F_AXIS': '0'}
    """
    out: dict[str, str] = {}
    for item in sets:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise ParamError(f"--set {item!r}: expected NAME=VALUE")
        out[name.strip()] = value.strip()
    return out


def table_of(mixer: str) -> MixerTable:
    """The primary table of MIXER (canned name/id or parameter file) as the firmware applies it."""
    from flightmix.firmware import canned_mixer

    if is_canned(mixer):
        return canned_mixer(mixer)
    from flightmix.firmware import Mixer
    from flightmix.params import load_params

    params = load_params(mixer)
    m = Mixer(params)
    if m.primary is None:
        raise MixerError(
            f"{mixer}: PRIMARY_MIXER = {params.int_value('PRIMARY_MIXER')} is not a valid mixer"
        )
    return m.primary


def secondary_of(mixer: str) -> MixerTable:
    """MIXER as the firmware applies it when it is the *secondary* mixer.

    The firmware pseudo-inverts a canned secondary; where that changes the table (vtail), the
    table itself is written as a custom secondary (SECONDARY_MIXER = 11), so that offboard
    commands get the mixer that was asked for."""
    from flightmix.firmware import canned_id

    if is_canned(mixer):
        return _canned_secondary(canned_id(mixer))
    table = table_of(mixer)
    if table.id == CUSTOM_MIXER_ID:
        return table  # the file's custom matrix (PRI_MIXER_a_b) becomes SEC_MIXER_a_b
    return _canned_secondary(table.id)


def _canned_secondary(mixer_id: int) -> MixerTable:
    from dataclasses import replace

    import numpy as np

    from flightmix.firmware import canned_mixer

    as_secondary = canned_mixer(mixer_id, as_secondary=True)
    table = canned_mixer(mixer_id)
    if np.allclose(as_secondary.matrix, table.matrix, atol=1e-5):
        return as_secondary
    print(
        f"flightmix: note: SECONDARY_MIXER = {mixer_id} ({table.name}) would be pseudo-inverted "
        f"by the firmware; writing its table as a custom secondary (SECONDARY_MIXER = "
        f"{CUSTOM_MIXER_ID}) instead",
        file=sys.stderr,
    )
    return replace(table, id=CUSTOM_MIXER_ID)


# -- JSON -----------------------------------------------------------------------------------------
def print_json(data: Any, out: TextIO | None = None) -> None:
    """Write ``data`` as :func:`dumps_json` and a newline to ``out`` (default stdout)."""
    (out or sys.stdout).write(dumps_json(data) + "\n")


def dumps_json(data: Any, indent: int = 0) -> str:
    """JSON with objects indented and lists of numbers or strings kept on one line.

    Always valid JSON: a number that is not finite (NaN, an infinity) is written as ``null``,
    and a warning on stderr names its field (``--json`` output never holds ``NaN`` or
    ``Infinity``, which JSON does not have).

    >>> print(dumps_json({"a": [1, 2], "b": {"c": None}}))
    {
      "a": [1, 2],
      "b": {
        "c": null
      }
    }
    """
    bad: list[str] = []
    text = _dumps(data, indent, bad, "")
    if bad:
        shown = ", ".join(bad[:10]) + (f" and {len(bad) - 10} more" if len(bad) > 10 else "")
        print(f"flightmix: warning: --json: not a finite number, written as null: {shown}",
              file=sys.stderr)  # fmt: skip
    return text


def _dumps(data: Any, indent: int, bad: list[str], path: str) -> str:
    pad = "  " * (indent + 1)
    if isinstance(data, dict):
        if not data:
            return "{}"
        items = [
            f"{pad}{json.dumps(k)}: {_dumps(v, indent + 1, bad, f'{path}.{k}' if path else str(k))}"
            for k, v in data.items()
        ]
        return "{\n" + ",\n".join(items) + "\n" + "  " * indent + "}"
    if isinstance(data, list | tuple):
        if any(isinstance(x, dict | list | tuple) for x in data):
            items = [pad + _dumps(v, indent + 1, bad, f"{path}[{n}]") for n, v in enumerate(data)]
            return "[\n" + ",\n".join(items) + "\n" + "  " * indent + "]"
        return (
            "["
            + ", ".join(_dumps(v, indent, bad, f"{path}[{n}]") for n, v in enumerate(data))
            + "]"
        )
    if isinstance(data, float) and not math.isfinite(data):
        bad.append(path or "the value")
        return "null"
    return json.dumps(data, allow_nan=False)


# -- what numba compiles ---------------------------------------------------------------------
class CompileNotes:
    """The command line's :class:`flightmix.jit.CompileObserver`: while numba compiles a kernel
    (once after an install), one line on stderr says what, that it happens once, and about how
    long. On a terminal the line is rewritten in place (``\\r``) with the seconds so far, and
    ended by :meth:`finish`; otherwise it is one plain line, the first time a compile of the
    command lasts :attr:`DELAY_S`. A kernel loaded from numba's cache (milliseconds) prints
    nothing.

    ``stream``: where the progress goes (the command's stderr; text starting with ``\\r``
    goes out at once); ``real``: the unheld stderr, for the plain line. With the environment
    variable ``FLIGHTMIX_COMPILE_NOTES=0`` nothing is printed.
    """

    #: A compile shorter than this (seconds) prints nothing: loading from numba's cache.
    DELAY_S = 1.0
    #: Seconds between two updates of the line on a terminal.
    TICK_S = 0.25

    def __init__(self, stream: Any, real: Any = None) -> None:
        self.stream = stream
        self.real = real if real is not None else stream
        isatty = getattr(stream, "isatty", None)
        self.tty = bool(isatty()) if isatty is not None else False
        self.done: list[str] = []  # "the batch mixer 3.1 s" on a terminal line
        self.line_open = False
        self.said = False  # the plain line was printed
        self.quiet = os.environ.get("FLIGHTMIX_COMPILE_NOTES", "").strip() == "0"
        # One watcher per compiling thread (a replay formats on one thread while it mixes on
        # another): its stop event and thread.
        self._watchers: dict[int, tuple[threading.Event, threading.Thread]] = {}
        self._lock = threading.Lock()

    def compile_started(self, what: str, typical_seconds: float | None) -> None:
        """Start watching a compile of ``what`` (on the calling thread)."""
        stop = threading.Event()
        start = time.perf_counter()
        watcher = threading.Thread(
            target=self._watch, args=(what, typical_seconds, start, stop),
            name="flightmix-compile-notes", daemon=True,
        )  # fmt: skip
        self._watchers[threading.get_ident()] = (stop, watcher)
        watcher.start()

    def compile_finished(self, what: str, seconds: float) -> None:
        """Stop watching; on a terminal, the line keeps what was compiled and in how long."""
        stop, watcher = self._watchers.pop(threading.get_ident(), (None, None))
        if stop is not None and watcher is not None:
            stop.set()
            watcher.join()
        if self.tty and seconds >= self.DELAY_S and not self.quiet:
            self.done.append(f"{what} {seconds:.1f} s")
            self._draw("")

    def finish(self) -> None:
        """End the terminal line (when one was drawn)."""
        if self.line_open:
            self._write_progress("\n")
            self.line_open = False

    # ------------------------------------------------------------------------------------
    def _watch(self, what: str, typical: float | None, start: float, stop: threading.Event) -> None:
        if stop.wait(self.DELAY_S) or self.quiet:
            return  # loaded from the cache, or not wanted
        about = f"about {typical:.0f} s on 2 cores" if typical else "a few seconds"
        if not self.tty:
            if not self.said:
                self.said = True
                self.real.write(
                    f"flightmix: note: numba is compiling {what} ({about}); this happens once "
                    "after an install, later runs load it from numba's cache\n"
                )
                self.real.flush()
            return
        while True:
            elapsed = time.perf_counter() - start
            self._draw(f"{what} {elapsed:.1f} s ({about})")
            if stop.wait(self.TICK_S):
                return

    def _draw(self, current: str) -> None:
        parts = [*self.done, current] if current else list(self.done)
        text = (
            "\rflightmix: compiling with numba, once after an install (cached for later runs): "
            + ", ".join(parts)
            + "\x1b[K"
        )
        with self._lock:
            self._write_progress(text)
            self.line_open = True

    def _write_progress(self, text: str) -> None:
        self.stream.write(text)
        self.stream.flush()

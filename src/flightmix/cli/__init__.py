"""The ``flightmix`` command line: parse, call the library, render text, JSON or files.

One module per subcommand (:mod:`flightmix.cli._show`, ``params``, ``mix``, ``design``, ``check``,
``plot``), each with ``add_parser(subparsers)``; what they share is in :mod:`flightmix.cli._common`.
Building the parser imports only the standard library and light modules: the library (numpy,
numba, matplotlib) is imported by each subcommand's ``run``, so ``flightmix --help`` is fast.

Exit codes (:mod:`flightmix.errors`): 0 ok; 1 the work ran but found an error (the firmware would
be in error, a check failed); 2 bad input (one line on stderr, no traceback); 130 interrupted.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from collections.abc import Sequence
from typing import Any

from flightmix import __version__
from flightmix.cli._common import (
    ArgumentParser,
    dumps_json,
    fail,
    parse_sets,
    print_json,
    resolve_params,
)
from flightmix.errors import EXIT_INTERRUPTED, FlightmixError

__all__ = [
    "PLUGIN_MODULES",
    "build_parser",
    "dumps_json",
    "main",
    "parse_sets",
    "print_json",
    "resolve_params",
]

#: Modules that add a subcommand, in the order of ``flightmix --help``: each has
#: ``add_parser(subparsers)`` (adding a parser whose defaults set ``run`` to a function
#: ``(args) -> exit code``). Imported only to build the CLI; keep their top-level imports light.
PLUGIN_MODULES: tuple[str, ...] = (
    "flightmix.cli._show",
    "flightmix.cli._params",
    "flightmix.cli._mix",
    "flightmix.cli._design",
    "flightmix.cli._check",
    "flightmix.cli._plot",
    "flightmix.cli._diff",
    "flightmix.cli._convert",
    "flightmix.cli._authority",
    "flightmix.cli._control",
    "flightmix.cli._sim",
    "flightmix.cli._board",
    "flightmix.cli._studio",
    "flightmix.cli._warmup",
)


class VersionAction(argparse.Action):
    """``--version``: prints ``flightmix X.Y.Z`` and exits 0; as JSON (``{"name": "flightmix",
    "version": "X.Y.Z"}``) when ``--json`` is on the command line too, so a script that asks
    for JSON gets JSON."""

    def __init__(self, option_strings: list[str], dest: str, json_wanted: bool = False) -> None:
        super().__init__(option_strings, dest, nargs=0, help="print the version and exit")
        self.json_wanted = json_wanted

    def __call__(self, parser: argparse.ArgumentParser, *args: object) -> None:
        if self.json_wanted:
            text = json.dumps({"name": "flightmix", "version": __version__})
        else:
            text = f"flightmix {__version__}"
        print(text)
        parser.exit(0)


def build_parser(argv: Sequence[str] = ()) -> ArgumentParser:
    """The argument parser of ``flightmix`` and its subcommands (``argv``: the arguments it
    will parse, for ``--version --json``)."""
    parser = ArgumentParser(
        prog="flightmix",
        description="The ROSflight mixer, exactly as the firmware computes it.",
    )
    json_wanted = any(
        isinstance(a, str) and (a == "--json" or a.startswith("--json=")) for a in argv
    )
    parser.add_argument("--version", action=VersionAction, json_wanted=json_wanted)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=ArgumentParser)
    for module in _plugin_modules():
        module.add_parser(sub)
    return parser


def _plugin_modules() -> list[Any]:
    modules = []
    for name in PLUGIN_MODULES:
        try:
            modules.append(importlib.import_module(name))
        except ModuleNotFoundError as exc:
            if exc.name is None or not name.startswith(exc.name):
                raise
    return modules


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``flightmix`` with ``argv``; returns the exit code.

    Text that cannot be encoded (a lone surrogate in a parameter name) is printed escaped; a
    closed pipe (``flightmix show quad_x | head -1``) ends the command quietly. What a command
    prints on stderr (notes, warnings) is held until it ends: after bad input the error is the
    only line (exit 2). Ctrl-C, also while the command line is still loading, prints one line
    and exits 130. Run as the ``flightmix`` command (``argv`` None), a Ctrl-C that comes after
    the work is done (the output is complete) no longer interrupts it.
    """
    import signal
    import threading

    flag = InterruptFlag()
    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGINT, flag)
    try:
        try:
            code = _main(argv, flag)
        finally:
            if argv is None:
                signal.signal(signal.SIGINT, signal.SIG_IGN)  # the work is done
            elif previous is not None:
                signal.signal(signal.SIGINT, previous)
        if flag.pending:  # raised where it was swallowed (a native callback): still interrupted
            raise KeyboardInterrupt
    except KeyboardInterrupt:
        print("flightmix: interrupted", file=sys.stderr)
        # What the interrupt left half built (an llvmlite object numba was making) fails in
        # its __del__ later, as the interpreter exits: that is no news to the user.
        sys.unraisablehook = _ignore_unraisable
        return EXIT_INTERRUPTED
    return code


def _ignore_unraisable(info: Any) -> None:
    """``sys.unraisablehook`` after an interrupt: nothing more is printed."""


class InterruptFlag:
    """The SIGINT handler while a command runs: it raises :class:`KeyboardInterrupt`, and
    remembers that it did (``pending``). A KeyboardInterrupt raised inside a native callback
    (numba compiling a kernel) is swallowed there; :mod:`flightmix.atomic` then refuses to
    put an output in place, and the command still exits 130."""

    def __init__(self) -> None:
        self.pending = False

    def __call__(self, signum: int, frame: object) -> None:
        self.pending = True
        raise KeyboardInterrupt


def _main(argv: Sequence[str] | None, flag: InterruptFlag) -> int:
    import warnings

    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None:
            reconfigure(errors="backslashreplace")
    words = list(sys.argv[1:] if argv is None else argv)
    args = build_parser(words).parse_args(words)
    real_stderr = sys.stderr
    held = HeldStderr(real_stderr)
    sys.stderr = held
    previous_hook = sys.unraisablehook
    from flightmix import jit
    from flightmix.cli._common import CompileNotes

    notes = CompileNotes(held, real_stderr)
    previous_observer = jit.set_compile_observer(notes)

    def unraisable(info: Any) -> None:
        if not isinstance(info.exc_value, KeyboardInterrupt):  # that one the flag keeps
            previous_hook(info)

    sys.unraisablehook = unraisable
    try:
        with warnings.catch_warnings():
            # numpy's floating-point RuntimeWarnings (an overflow deep in a computation on
            # absurd input) are not messages for the user: the result is checked instead.
            warnings.simplefilter("ignore", RuntimeWarning)
            code = int(args.run(args))
    except BrokenPipeError:
        _quiet_stdout()
        code = 0
    except FlightmixError as exc:
        # The library tells Python callers force=True; on the command line it is --force.
        message = str(exc).replace("pass force=True to overwrite", "use --force to overwrite")
        return _fail_alone(held, real_stderr, message)
    except OSError as exc:
        name = f"{exc.filename}: " if exc.filename else ""
        return _fail_alone(held, real_stderr, f"{name}{exc.strerror or exc}")
    except BaseException:
        held.discard()
        raise
    finally:
        jit.set_compile_observer(previous_observer)
        notes.finish()
        sys.stderr = real_stderr
        sys.unraisablehook = previous_hook
    if flag.pending:
        held.discard()
        raise KeyboardInterrupt
    held.release()
    return code


def _fail_alone(held: HeldStderr, real_stderr: Any, message: str) -> int:
    """Drop what the command held for stderr and print the error, alone."""
    held.discard()
    sys.stderr = real_stderr
    return fail(message)


class HeldStderr:
    """Standard error while a command runs: what is written is kept, then printed when the
    command ends (:meth:`release`) or dropped when it ends in bad input (:meth:`discard`), so
    that an error is the last and only line. A progress line (starting ``\\r``, written only to
    a terminal) goes out at once."""

    def __init__(self, real: Any) -> None:
        self.real = real
        self.held: list[str] = []
        self.open_line = False  # a progress line without its newline yet

    def write(self, text: str) -> int:
        if text.startswith("\r") or (self.open_line and text == "\n"):
            self.real.write(text)
            self.real.flush()
            self.open_line = not text.endswith("\n")
        else:
            self.held.append(text)
        return len(text)

    def flush(self) -> None:
        """Held text is written by :meth:`release`."""

    def isatty(self) -> bool:
        return bool(self.real.isatty())

    def fileno(self) -> int:
        return int(self.real.fileno())

    @property
    def encoding(self) -> str:
        return str(getattr(self.real, "encoding", "utf-8"))

    @property
    def errors(self) -> str | None:
        return getattr(self.real, "errors", None)

    def release(self) -> None:
        """Print what was held."""
        if self.held:
            self.real.write("".join(self.held))
            self.held.clear()
        self.real.flush()

    def discard(self) -> None:
        """Drop what was held (ending an open progress line)."""
        self.held.clear()
        if self.open_line:
            self.real.write("\n")
            self.open_line = False


def _quiet_stdout() -> None:
    """After a broken pipe: point stdout at the null device, so that flushing it at exit does not
    print a second error."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass

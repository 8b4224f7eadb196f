"""The one exception hierarchy of flightmix, and the exit codes of the ``flightmix`` command.

Every error flightmix raises on bad input derives from :class:`FlightmixError`, so a caller can
catch one type, and also from the matching built-in exception (``ValueError`` for a bad value,
``FileExistsError`` for an output that exists, ``ImportError`` for a missing optional extra,
``TypeError`` for an argument of the wrong type), so code written against the built-ins keeps
working. Messages are one line and name the thing that is wrong: the file and line where there is
one, then the parameter or field, then what was expected and what was found, e.g.
``params.yaml:12: PRI_MIXER_OUT_3: expected an integer, got 4.2``.

The tree::

    FlightmixError
    +-- ParamError (ValueError)             a parameter name, type or value
    |   +-- ParamFileError                  a parameter file
    |       +-- CheckInputError             a file ``flightmix check`` cannot check
    +-- MixerError (ValueError)             a mixer name, id, table or command
    +-- CommandFileError (ValueError)       a batch command file (CSV)
    +-- OutputExistsError (FileExistsError) an output exists and --force was not given
    +-- OutputPathError (ValueError)        an output path that cannot be written as asked
    +-- OutputWriteError (OSError)          the system refused to write an output
    +-- AirframeError (ValueError)          an airframe description
    +-- DesignError (ValueError)            a designed mixer that does not fit its merge target
    +-- BoardError (ValueError)             an unknown board, a bad board table
    +-- PlotError (ValueError)              a source or picture that cannot be drawn
    |   +-- PlotUnavailableError (ImportError)  matplotlib is not installed
    +-- ArgumentTypeError (TypeError)       a Python caller passed an argument of the wrong type

>>> issubclass(ParamFileError, ValueError), issubclass(OutputExistsError, FileExistsError)
(True, True)
>>> str(OutputExistsError("out.yaml: exists; use --force to overwrite"))
'out.yaml: exists; use --force to overwrite'
"""

from __future__ import annotations

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_FOUND_ERROR",
    "EXIT_INTERRUPTED",
    "EXIT_OK",
    "AirframeError",
    "AllocationError",
    "ArgumentTypeError",
    "ArmingError",
    "AuthorityError",
    "BoardError",
    "BoardLinkError",
    "BoardRefusedError",
    "CheckInputError",
    "CommandFileError",
    "ControllerInputError",
    "DesignError",
    "FlightmixError",
    "FormatError",
    "MixerError",
    "OutputExistsError",
    "OutputPathError",
    "OutputWriteError",
    "ParamError",
    "ParamFileError",
    "PlotError",
    "PlotUnavailableError",
    "ScenarioError",
    "SimError",
    "StudioError",
    "StudioFileMissingError",
    "StudioPathError",
    "StudioRequestError",
    "expect_type",
    "located",
    "one_line",
]

#: Exit code: the command did its work and found nothing wrong.
EXIT_OK = 0
#: Exit code: the command did its work and found an error (the firmware would be in error, a check
#: found an error, a design cannot hover).
EXIT_FOUND_ERROR = 1
#: Exit code: bad input (one line on stderr starting ``flightmix: error:``, no traceback).
EXIT_BAD_INPUT = 2
#: Exit code: interrupted (Ctrl-C), as a shell reports SIGINT (128 + 2).
EXIT_INTERRUPTED = 130


#: The most characters of a message :func:`one_line` keeps by default (a 5,000-character
#: argument or a 50 MB one-line file is not echoed whole).
MESSAGE_LIMIT = 400
#: The most characters ``str()`` of a :class:`FlightmixError` keeps.
ERROR_TEXT_LIMIT = 1000


def one_line(message: str, limit: int = MESSAGE_LIMIT) -> str:
    """``message`` safe to print as one line: newlines and other control characters, lone
    surrogates (names with bytes that are not UTF-8) shown as escapes, cut in the middle to at
    most ``limit`` characters.

    >>> one_line("bad\\nname \\udcff")
    'bad\\\\nname \\\\xff'
    >>> len(one_line("x" * 5000)) <= 400
    True
    """
    out = []
    for ch in message:
        code = ord(ch)
        if 0xDC80 <= code <= 0xDCFF:
            out.append(f"\\x{code - 0xDC00:02x}")  # a byte that was not UTF-8
        elif 0xD800 <= code <= 0xDFFF or (not ch.isprintable() and ch != " "):
            out.append(ch.encode("unicode_escape").decode("ascii"))
        else:
            out.append(ch)
    text = "".join(out)
    if len(text) > limit:
        half = (limit - 5) // 2
        text = f"{text[:half]} ... {text[-half:]}"
    return text


class FlightmixError(Exception):
    """Base class of every error flightmix raises on bad input.

    ``str()`` of one is always a single printable line of at most :data:`ERROR_TEXT_LIMIT`
    characters (see :func:`one_line`): a file or key name holding a newline, or a huge value,
    cannot make it two lines or megabytes long.

    >>> str(ParamError("a\\nb.yaml:1: bad"))
    'a\\\\nb.yaml:1: bad'
    """

    def __str__(self) -> str:
        return one_line(super().__str__(), ERROR_TEXT_LIMIT)


class ParamError(FlightmixError, ValueError):
    """A parameter name, type or value is wrong (unknown name, value that does not fit its type)."""


class ParamFileError(ParamError):
    """A parameter file cannot be read: malformed YAML, missing keys, duplicates, bad values."""


class CheckInputError(ParamFileError):
    """A file that ``flightmix check`` cannot check: not a parameter list at all."""


class MixerError(FlightmixError, ValueError):
    """A mixer name, id or command is wrong (unknown canned mixer, NaN command, wrong shape)."""


class CommandFileError(FlightmixError, ValueError):
    """A batch command file (CSV) cannot be read."""


class OutputExistsError(FlightmixError, FileExistsError):
    """An output file already exists and overwriting it was not asked for (no ``--force``)."""

    def __str__(self) -> str:
        # OSError formats ``OSError(errno, strerror)`` specially; keep the plain message.
        text = str(self.args[0]) if len(self.args) == 1 else super().__str__()
        return one_line(text, ERROR_TEXT_LIMIT)


class OutputWriteError(FlightmixError, OSError):
    """The system refused to write an output (no such folder, no permission, a name too long,
    a full disk): an :class:`OSError` with ``errno``, ``strerror`` and ``filename`` set.

    >>> str(OutputWriteError(2, "No such file or directory", "out/x.yaml"))
    'out/x.yaml: cannot write: No such file or directory'
    """

    def __str__(self) -> str:
        text = f"{self.filename}: cannot write: {self.strerror}" if self.strerror else ""
        return one_line(text or super().__str__(), ERROR_TEXT_LIMIT)


class OutputPathError(FlightmixError, ValueError):
    """An output path cannot be written as asked (empty name, a device or FIFO, a directory)."""


class AirframeError(FlightmixError, ValueError):
    """An airframe description is wrong (missing field, bad value, uncontrollable layout)."""


class DesignError(FlightmixError, ValueError):
    """A designed mixer does not fit the parameters it is merged into (e.g. a secondary mixer
    whose outputs the primary's header does not drive)."""


class BoardError(FlightmixError, ValueError):
    """An unknown board name, or a board table that is not consistent."""


class PlotError(FlightmixError, ValueError):
    """A source cannot be drawn (no valid mixer, an unknown file kind, a bad output name)."""


class PlotUnavailableError(PlotError, ImportError):
    """matplotlib is not installed (it is the optional extra ``flightmix[plot]``)."""


class ArgumentTypeError(FlightmixError, TypeError):
    """A Python caller passed an argument of the wrong type; the message names the argument."""


def expect_type(value: object, expected: type | tuple[type, ...], argument: str, what: str) -> None:
    """Raise :class:`ArgumentTypeError` unless ``value`` is an instance of ``expected``.

    >>> expect_type(5, str, "path", "a file name")
    Traceback (most recent call last):
    ...
    flightmix.errors.ArgumentTypeError: path: expected a file name, got int
    """
    if not isinstance(value, expected):
        raise ArgumentTypeError(f"{argument}: expected {what}, got {type(value).__name__}")


def located(path: object, line: int | None, message: str) -> str:
    """Format ``message`` with a ``file:line:`` prefix where the location is known.

    >>> located("params.yaml", 12, "PRI_MIXER_OUT_3: expected an integer, got 4.2")
    'params.yaml:12: PRI_MIXER_OUT_3: expected an integer, got 4.2'
    >>> located(None, None, "oops")
    'oops'
    """
    if path is None:
        return message
    if line is None:
        return f"{path}: {message}"
    return f"{path}:{line}: {message}"


class SimError(FlightmixError, ValueError):
    """A simulation cannot run as asked (an airframe without inertia, a bad option)."""


class ScenarioError(SimError):
    """A scenario (built-in name or YAML timeline) is wrong: unknown name, bad field or time."""


class ControllerInputError(FlightmixError, ValueError):
    """An input of the firmware controller is wrong (a malformed case file, a bad step field)."""


class ArmingError(FlightmixError, RuntimeError):
    """The board refuses to arm (an error is set, e.g. an invalid FAILSAFE_THR)."""


class FormatError(FlightmixError, ValueError):
    """A file of another tool's format (PX4, ArduPilot, Betaflight, rosflight_sim, roscopter)
    cannot be read or an airframe cannot be written in it; one line naming file, line, field."""


class BoardLinkError(FlightmixError, ConnectionError):
    """The board cannot be reached or does not answer (names the port and how long it waited)."""


class BoardRefusedError(FlightmixError, RuntimeError):
    """A push is refused before anything is sent: the board is armed, or the file has errors."""


class AllocationError(FlightmixError, ValueError):
    """An allocator cannot be made for this effectiveness or bounds, or a wanted wrench is
    malformed."""


class AuthorityError(FlightmixError, ValueError):
    """An authority analysis cannot be made for this target (not a multirotor, an invalid
    primary mixer, a canned mixer with ``USE_MOTOR_PARAM = 1``, a bad option)."""


class StudioError(FlightmixError, RuntimeError):
    """flightmix studio cannot start: its address is in use, or the studio extra is missing."""


class StudioRequestError(FlightmixError, ValueError):
    """A studio request that is refused as the command would refuse it (HTTP 400): a missing or
    mistyped field, or input refused after a look at it (``extra``: more of the answer, e.g. the
    preflight check's findings)."""

    def __init__(self, message: str, extra: dict[str, object] | None = None) -> None:
        super().__init__(message)
        self.extra = dict(extra or {})


class StudioPathError(FlightmixError, PermissionError):
    """A studio path that is not inside its folder: absolute, ``..``, a symlink out (HTTP 403)."""


class StudioFileMissingError(FlightmixError, FileNotFoundError):
    """A file the studio was asked to open is not in its folder (HTTP 404)."""

"""Text and JSON renderings of a :class:`~flightmix.check.CheckReport`.

The text form is a compact table, one finding per line (severity, rule id, file line, message
and fix), then a summary line. Colours (severity only) are used only when asked for, which
``flightmix check`` does when standard output is a terminal and ``NO_COLOR`` is not set.
"""

from __future__ import annotations

import os
import re
from typing import TextIO

from flightmix.check._api import CheckReport
from flightmix.check._findings import Severity

_COLOURS = {
    Severity.ERROR: "\033[1;31m",
    Severity.WARNING: "\033[33m",
    Severity.INFO: "\033[36m",
}
_RESET = "\033[0m"
_DIM = "\033[2m"
#: A number that is a negative zero as printed (``-0``, ``-0.0``, ``-0.000``, ``-0e+00``).
_NEGATIVE_ZERO = re.compile(r"(?<![\w.])-(0(?:\.0*)?(?:e[+-]?0+)?)(?![\w.])")


def no_negative_zero(text: str) -> str:
    """``text`` with every number printed as a negative zero written without its sign.

    >>> no_negative_zero("limits -0 .. +0.5, x = -0.000 m, -0.01 and v-0 kept")
    'limits 0 .. +0.5, x = 0.000 m, -0.01 and v-0 kept'
    """
    return _NEGATIVE_ZERO.sub(r"\1", text)


def use_colour(stream: TextIO) -> bool:
    """Colours for ``stream``: only a terminal, and not when ``NO_COLOR`` is set."""
    if os.environ.get("NO_COLOR"):
        return False
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty())


def _plural(n: int, word: str) -> str:
    if word == "info":
        return f"{n} info"
    return f"{n} {word}{'' if n == 1 else 's'}"


def summary_line(report: CheckReport) -> str:
    """``3 errors, 1 warning, 2 info: do not arm`` (or ``no errors ...``)."""
    counts = ", ".join(_plural(report.count(s), s.value) for s in Severity)
    if report.errors:
        verdict = "fix the errors before arming"
    elif report.warnings:
        verdict = "no errors; review the warnings before flying"
    else:
        verdict = "no errors, no warnings"
    return f"{counts}: {verdict}"


def render_text(report: CheckReport, *, colour: bool = False) -> str:
    """The findings table of ``report`` and a summary line.

    >>> from flightmix.check._api import check_text
    >>> r = check_text("- {name: PRIMARY_MIXER, type: 6, value: 12}", "p.yaml")
    >>> lines = render_text(r).splitlines()
    >>> lines[0], lines[-1]
    ('p.yaml (board varmint)', '1 error, 1 warning, 0 info: fix the errors before arming')
    >>> lines[1].split()[:4]
    ['error', 'primary-invalid', '1', 'PRIMARY_MIXER']
    """
    head = report.source or "parameters"
    extras = [f"board {report.board.name}"]
    if report.airframe:
        extras.append(f"airframe {report.airframe}")
    lines = [f"{head} ({', '.join(extras)})"]
    if report.findings:
        sev_w = max(len(f.severity.value) for f in report.findings)
        rule_w = max(len(f.rule) for f in report.findings)
        line_w = max(len(str(f.line)) if f.line else 1 for f in report.findings)
        for f in report.findings:
            sev = f.severity.value.ljust(sev_w)
            rule = f.rule.ljust(rule_w)
            where = (str(f.line) if f.line else "-").rjust(line_w)
            if colour:
                sev = f"{_COLOURS[f.severity]}{sev}{_RESET}"
                where = f"{_DIM}{where}{_RESET}"
            lines.append(f"{sev}  {rule}  {where}  {no_negative_zero(f.text())}")
    else:
        lines.append("no findings")
    lines.append(summary_line(report))
    return "\n".join(lines)

"""Preflight checks of parameter files: every mistake we know of, before the vehicle is armed.

:func:`check_file` reads a parameter file as rosflight_io would (reporting what it would skip
silently), :func:`check_params` runs the rules on a parameter set; both give
:class:`Finding` objects with a stable rule id (:data:`RULES`), a severity, a one-line message
and a fix.
"""

from flightmix.check.api import CheckReport, check_file, check_params, check_text
from flightmix.check.findings import RULES, Finding, Rule, Severity
from flightmix.check.scan import CheckInputError, ScanResult, scan_file, scan_text

__all__ = [
    "RULES",
    "CheckInputError",
    "CheckReport",
    "Finding",
    "Rule",
    "ScanResult",
    "Severity",
    "check_file",
    "check_params",
    "check_text",
    "scan_file",
    "scan_text",
]

"""Preflight checks of parameter files: every mistake we know of, before the vehicle is armed.

:func:`check_file` reads a parameter file as rosflight_io would (reporting what it would skip
silently), :func:`check_params` runs the rules on a parameter set; both give
:class:`Finding` objects with a stable rule id (:data:`RULES`), a severity, a one-line message
and a fix.
"""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:  # pragma: no cover - at run time see __getattr__
    from flightmix.check._airframes import expected_airframe
    from flightmix.check._api import CheckReport, check_file, check_params, check_text
    from flightmix.check._declared import declare
    from flightmix.check._findings import RULES, Finding, Rule, Severity
    from flightmix.check._render import render_text, use_colour
    from flightmix.check._scan import CheckInputError, ScanResult, scan_file, scan_text

#: Where each public name is defined: name -> module (imported on first use).
_EXPORTS: dict[str, str] = {
    "RULES": "flightmix.check._findings",
    "CheckInputError": "flightmix.check._scan",
    "CheckReport": "flightmix.check._api",
    "Finding": "flightmix.check._findings",
    "Rule": "flightmix.check._findings",
    "ScanResult": "flightmix.check._scan",
    "Severity": "flightmix.check._findings",
    "check_file": "flightmix.check._api",
    "check_params": "flightmix.check._api",
    "check_text": "flightmix.check._api",
    "declare": "flightmix.check._declared",
    "expected_airframe": "flightmix.check._airframes",
    "render_text": "flightmix.check._render",
    "scan_file": "flightmix.check._scan",
    "scan_text": "flightmix.check._scan",
    "use_colour": "flightmix.check._render",
}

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
    "declare",
    "expected_airframe",
    "render_text",
    "scan_file",
    "scan_text",
    "use_colour",
]


def __getattr__(name: str) -> object:
    """Import a public name on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flightmix.check' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))

"""Test configuration shared by the whole suite: Hypothesis profiles.

Property tests are derandomised by default (the same examples on every run, so a red suite is
reproducible): profile ``dev``, and ``ci`` (also without the example database) when the ``CI``
environment variable is set. ``HYPOTHESIS_PROFILE=random`` explores new examples by hand; keep
every failing example it finds as an ``@example`` on the test. Each pytest-xdist worker imports
this file, so every worker runs the same profile (tests/test_suite.py checks it).

The suite runs on pytest-xdist workers (``-n auto --dist loadfile`` in pyproject.toml):
:func:`pytest_xdist_auto_num_workers` makes ``auto`` one worker per usable core, at most
:data:`MAX_WORKERS`, and :func:`pytest_testnodedown` brings the workers' summary lines (see
``tests/firmware/conftest.py``) to the terminal of the controlling process.
"""

from __future__ import annotations

import os
from typing import Any

import pytest
from hypothesis import HealthCheck, settings

# What a test prints on stderr must not depend on whether numba's cache was warm (the compile
# notes are tested with the variable unset: tests/test_jit.py).
os.environ.setdefault("FLIGHTMIX_COMPILE_NOTES", "0")

_COMMON = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow]}
settings.register_profile("dev", derandomize=True, **_COMMON)
settings.register_profile(
    "ci",
    derandomize=True,
    database=None,
    print_blob=True,
    **_COMMON,
)
settings.register_profile("random", derandomize=False, **_COMMON)
settings.load_profile(
    os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI") else "dev")
)

#: The most workers ``-n auto`` starts: the developers' guide sizes the suite for 2 cores, each
#: worker compiles its own numba kernels (seconds each on a cold cache), and the parallel kernels
#: and the dask test start threads and processes of their own.
MAX_WORKERS = 2

#: Where a worker puts its lines for the end of the terminal summary: a list of strings under
#: this key of ``config.workeroutput`` (``tests/firmware/conftest.py`` writes one).
SUMMARY_KEY = "flightmix_summary_lines"

#: The workers' summary lines, gathered by the controlling process as each worker finishes.
_WORKER_LINES: list[str] = []


def usable_cores() -> int:
    """The number of CPU cores this process may run on (its affinity mask, where known)."""
    affinity = getattr(os, "sched_getaffinity", None)
    if affinity is not None:
        return len(affinity(0))
    return os.cpu_count() or 1


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_auto_num_workers(config: pytest.Config) -> int | None:
    """``-n auto``: one worker per usable core, at most :data:`MAX_WORKERS`.

    ``PYTEST_XDIST_AUTO_NUM_WORKERS`` (pytest-xdist's own variable) still chooses the number:
    returning None leaves the choice to pytest-xdist. ``-n 4`` on the command line overrides
    ``auto``, and ``-n 0`` runs the suite in one process (``-s``, ``--pdb``).
    """
    if os.environ.get("PYTEST_XDIST_AUTO_NUM_WORKERS"):
        return None
    return max(1, min(MAX_WORKERS, usable_cores()))


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node: Any, error: object) -> None:
    """The controlling process: keep the summary lines of a worker that finished."""
    _WORKER_LINES.extend(getattr(node, "workeroutput", {}).get(SUMMARY_KEY, []))


def pytest_terminal_summary(terminalreporter: Any) -> None:
    for line in _WORKER_LINES:
        terminalreporter.write_line(line)

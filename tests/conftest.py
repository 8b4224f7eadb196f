"""Test configuration shared by the whole suite: Hypothesis profiles.

Property tests are derandomised by default (the same examples on every run, so a red suite is
reproducible): profile ``dev``, and ``ci`` (also without the example database) when the ``CI``
environment variable is set. ``HYPOTHESIS_PROFILE=random`` explores new examples by hand; keep
every failing example it finds as an ``@example`` on the test.
"""

from __future__ import annotations

import os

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

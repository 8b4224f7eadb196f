"""The suite's own set-up: two pytest-xdist workers, and the same derandomised property tests in
each of them (tests/conftest.py)."""

from __future__ import annotations

import os
import tomllib
from pathlib import Path

import pytest
from hypothesis import settings

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))


def _conftest(config: pytest.Config) -> object:
    """The root conftest module as pytest loaded it (its hooks are what pytest-xdist calls)."""
    for plugin in config.pluginmanager.get_plugins():
        file = getattr(plugin, "__file__", None)
        if file and Path(file) == ROOT / "tests" / "conftest.py":
            return plugin
    raise AssertionError("tests/conftest.py is not loaded")


def test_the_suite_runs_on_workers_that_keep_each_file_together() -> None:
    addopts = PYPROJECT["tool"]["pytest"]["ini_options"]["addopts"].split()
    assert "-n" in addopts and addopts[addopts.index("-n") + 1] == "auto"
    assert "--dist" in addopts and addopts[addopts.index("--dist") + 1] == "loadfile"
    extra = PYPROJECT["project"]["optional-dependencies"]["test"]
    assert any(req.startswith("pytest-xdist") for req in extra)


@pytest.mark.parametrize(
    ("cores", "env", "workers"),
    [(1, None, 1), (2, None, 2), (64, None, 2), (64, "5", None)],
    ids=["one-core", "two-cores", "many-cores", "xdist-variable"],
)
def test_auto_is_one_worker_per_core_and_at_most_two(
    cores: int,
    env: str | None,
    workers: int | None,
    monkeypatch: pytest.MonkeyPatch,
    pytestconfig: pytest.Config,
) -> None:
    conftest = _conftest(pytestconfig)
    monkeypatch.setattr(conftest, "usable_cores", lambda: cores)
    if env is None:
        monkeypatch.delenv("PYTEST_XDIST_AUTO_NUM_WORKERS", raising=False)
    else:
        monkeypatch.setenv("PYTEST_XDIST_AUTO_NUM_WORKERS", env)
    # None: pytest-xdist's own hook reads its variable
    assert conftest.pytest_xdist_auto_num_workers(pytestconfig) == workers  # type: ignore[attr-defined]


def test_property_tests_are_derandomised_in_this_worker() -> None:
    if os.environ.get("HYPOTHESIS_PROFILE") == "random":
        pytest.skip("HYPOTHESIS_PROFILE=random explores new examples on purpose")
    current = settings()
    assert current.derandomize and current.database is None
    assert current.deadline is None

"""Helpers for the firmware-mixer tests: the firmware's own example data, loaded, never typed.

``tests/data/firmware_examples.jsonl`` holds one configuration per line (see
``docs/firmware/mixer.md``): ``params`` applied on top of the defaults plus PRIMARY_MIXER =
``primary`` and SECONDARY_MIXER = ``secondary``; ``battery`` null -> ``None``; ``rho`` null ->
1.225; ``aux`` a list of ``{channel, type, value}``.

Any test that takes an ``example_case`` argument is parametrised over every case of the file, and
one that takes ``example_config`` over every configuration (see :func:`pytest_generate_tests`), with
readable ids ``L<line>:<note>#<case>``.
"""

from __future__ import annotations

import json
import pathlib
import re
from dataclasses import dataclass
from typing import Any

import pytest

DATA = pathlib.Path(__file__).parents[1] / "data"
EXAMPLES_FILE = DATA / "firmware_examples.jsonl"
CANNED_FILE = DATA / "firmware_canned_mixers.json"

DEFAULT_RHO = 1.225


@dataclass(frozen=True)
class ExampleConfig:
    """One line of firmware_examples.jsonl, with the arguments flightmix takes."""

    line: int
    note: str
    params: dict[str, Any]
    battery: float | None
    rho: float
    aux: dict[int, tuple[str, float]] | None
    cases: tuple[dict[str, Any], ...]

    @property
    def id(self) -> str:
        return f"L{self.line}:{_slug(self.note)}"

    def mix_kwargs(self) -> dict[str, Any]:
        return {"battery_voltage": self.battery, "rho": self.rho, "aux": self.aux}


@dataclass(frozen=True)
class ExampleCase:
    config: ExampleConfig
    index: int
    u: list[float]
    override: int
    armed: bool
    raw: list[float]
    pwm_us: list[int]

    @property
    def id(self) -> str:
        return f"{self.config.id}#{self.index}"


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9+]+", "_", text).strip("_")


def load_configs() -> list[ExampleConfig]:
    configs = []
    with EXAMPLES_FILE.open(encoding="utf-8") as f:
        for line_no, line in enumerate(f, start=1):
            if not line.strip():
                continue
            d = json.loads(line)
            params = dict(d["params"])
            params["PRIMARY_MIXER"] = d["primary"]
            params["SECONDARY_MIXER"] = d["secondary"]
            aux = {int(a["channel"]): (a["type"], a["value"]) for a in d["aux"]} or None
            configs.append(
                ExampleConfig(
                    line=line_no,
                    note=d["note"],
                    params=params,
                    battery=d["battery"],
                    rho=DEFAULT_RHO if d["rho"] is None else d["rho"],
                    aux=aux,
                    cases=tuple(d["cases"]),
                )
            )
    return configs


def load_cases(configs: list[ExampleConfig] | None = None) -> list[ExampleCase]:
    out = []
    for cfg in configs if configs is not None else load_configs():
        for i, c in enumerate(cfg.cases):
            out.append(
                ExampleCase(cfg, i, c["u"], c["override"], c["armed"], c["raw"], c["pwm_us"])
            )
    return out


def load_canned() -> dict[int, dict[str, Any]]:
    d = json.loads(CANNED_FILE.read_text(encoding="utf-8"))
    return {int(k): v for k, v in d.items() if not k.startswith("_")}


CONFIGS = load_configs()
CASES = load_cases(CONFIGS)

#: Filled by the example tests, printed in the terminal summary.
PWM_STATS: dict[str, int] = {}


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers",
        "subprocess: runs flightmix in a fresh interpreter (FLIGHTMIX_NO_JIT=1); a few seconds",
    )


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if "example_case" in metafunc.fixturenames:
        metafunc.parametrize("example_case", CASES, ids=[c.id for c in CASES])
    if "example_config" in metafunc.fixturenames:
        metafunc.parametrize("example_config", CONFIGS, ids=[c.id for c in CONFIGS])


@pytest.fixture(scope="session")
def example_configs() -> list[ExampleConfig]:
    return CONFIGS


@pytest.fixture(scope="session")
def example_cases() -> list[ExampleCase]:
    return CASES


@pytest.fixture(scope="session")
def canned_data() -> dict[int, dict[str, Any]]:
    return load_canned()


@pytest.fixture(scope="session")
def pwm_stats() -> dict[str, int]:
    return PWM_STATS


def _pwm_summary() -> str:
    return (
        "firmware examples: {exact_values}/{values} pulse widths exact, "
        "{exact_cases}/{cases} cases exact on every channel".format(**PWM_STATS)
    )


def pytest_sessionfinish(session: pytest.Session) -> None:
    """A pytest-xdist worker sends its summary line to the controlling process, which prints it
    (``SUMMARY_KEY`` of tests/conftest.py); a worker's own terminal summary is never shown."""
    output: dict[str, Any] | None = getattr(session.config, "workeroutput", None)
    if output is not None and PWM_STATS:
        output.setdefault("flightmix_summary_lines", []).append(_pwm_summary())


def pytest_terminal_summary(terminalreporter: Any) -> None:
    if PWM_STATS:
        terminalreporter.write_line(_pwm_summary())

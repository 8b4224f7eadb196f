"""What the full runs of ``fuzz.py --seed 1`` and ``--seed 2`` (about 22,700 runs each) found on
2026-12-20 (issue 14), one test per class; the inputs are small enough to keep here."""

from __future__ import annotations

import json

import pytest

from flightmix import __version__
from flightmix.cli import main


@pytest.mark.parametrize(
    "argv",
    [
        ["--json=1", "--json=1", "--version", "--json", "--dpi"],  # the fuzzer's input
        ["--version", "--json"],
        ["--json", "--version"],
    ],
)
def test_version_asked_for_with_json_is_json(
    argv: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    """``--version`` exits 0 before the rest is parsed; with ``--json`` on the line a script
    still gets JSON (it got ``flightmix 0.1.0``)."""
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 0
    out, err = capsys.readouterr()
    assert json.loads(out) == {"name": "flightmix", "version": __version__}
    assert err == ""


def test_version_without_json_is_text(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["--version"])
    assert capsys.readouterr().out == f"flightmix {__version__}\n"

"""What the full runs of ``fuzz.py --seed 1`` and ``--seed 2`` (about 22,700 runs each) found on
2026-12-20 (issue 14), one test per class; the inputs are small enough to keep here."""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path

import pytest

from flightmix import __version__, load_airframe
from flightmix.cli import main
from flightmix.errors import AirframeError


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


AIRFRAMES = Path(__file__).resolve().parents[1] / "examples" / "airframes"


@pytest.mark.parametrize(
    ("old", "field"),
    [("name: quadplane", "name"), ("{name: aileron,", "surfaces[0].name")],
)
def test_names_longer_than_100_characters_are_refused_at_their_field(
    tmp_path: Path, old: str, field: str
) -> None:
    """A 1,000-character surface name reached the picture, whose layout then collapsed with a
    matplotlib warning on stderr."""
    text = (AIRFRAMES / "quadplane.yaml").read_text()
    assert old in text
    path = tmp_path / "long.yaml"
    path.write_text(
        text.replace(old, old.replace("aileron", "x" * 1000).replace("quadplane", "x" * 1000), 1)
    )
    with pytest.raises(
        AirframeError, match=rf"{re.escape(field)}: expected at most 100 characters"
    ):
        load_airframe(path)
    path.write_text(
        text.replace(old, old.replace("aileron", "x" * 100).replace("quadplane", "x" * 100), 1)
    )
    assert load_airframe(path).name


def test_long_surface_names_are_drawn_short_and_without_warnings(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    from flightmix.plot._draw import render
    from flightmix.plot._source import load_source

    path = tmp_path / "long.yaml"
    text = (AIRFRAMES / "quadplane.yaml").read_text()
    path.write_text(text.replace("{name: aileron,", "{name: " + "x" * 100 + ",", 1))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        drawing = render(load_source(path))
        drawing.savefig("png")
    labels = [str(s.label.get_text()) for s in drawing.surfaces]
    long = [t for t in labels if "xxx" in t]
    assert long and all(len(t.split("\n")[0]) < 45 for t in long), long


def test_an_airframe_of_a_thousand_rotors_is_refused_as_it_is_read(tmp_path: Path) -> None:
    """Seed 2: 1,000 rotors took ``plot`` 12 s (past the fuzzer's 20 s under load). A mixer
    drives 10 outputs; a file may list up to 64 actuators (the design then says what is wrong)
    and no more."""
    text = (AIRFRAMES / "hex_x.yaml").read_text()
    rotor = "  - {output: 0, arm_m: 0.275, angle_deg: 30, spin: CCW}\n"
    head = text[: text.index("rotors:")] + "rotors:\n"
    path = tmp_path / "many.yaml"
    path.write_text(head + rotor * 1000)
    with pytest.raises(
        AirframeError, match=r"many\.yaml:\d+: rotors, surfaces: expected at most 64 actuators"
    ):
        load_airframe(path)
    path.write_text(head + rotor * 64)
    assert len(load_airframe(path).rotors) == 64


def test_after_an_interrupt_nothing_more_is_printed(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Scale 0.1, seed 1, kill test: a Ctrl-C while numba built an llvmlite object printed
    ``flightmix: interrupted`` and then, as the interpreter exited, that half-built object's
    failing ``__del__`` ("Exception ignored in ..."): 11 lines instead of one."""
    import gc
    import sys

    import flightmix.cli as cli

    seen: list[object] = []
    monkeypatch.setattr(sys, "unraisablehook", seen.append)  # restored afterwards

    def interrupted(argv: object = ()) -> None:
        raise KeyboardInterrupt

    class HalfBuilt:
        def __del__(self) -> None:
            raise AttributeError("'PassBuilder' object has no attribute '_as_parameter_'")

    monkeypatch.setattr(cli, "build_parser", interrupted)
    assert main(["mix", "--mixer", "quad_x"]) == 130
    obj = HalfBuilt()
    del obj
    gc.collect()
    assert seen == []
    assert capsys.readouterr().err == "flightmix: interrupted\n"

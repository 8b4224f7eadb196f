"""One vocabulary across commands (issue 20, item 8): written files without float noise or
``-0``, and "did you mean" for mistyped canned mixer names wherever a MIXER is accepted."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from flightmix.cli import main
from flightmix.errors import FlightmixError
from flightmix.firmware._mixer import Mixer
from flightmix.formats._convert import FORMATS, convert_text
from flightmix.params import load_params
from flightmix.params._paramfile import real32_text
from flightmix.params._paramset import ParamSet

ROOT = Path(__file__).resolve().parents[1]
AIRFRAMES = sorted((ROOT / "examples" / "airframes").glob("*.yaml"))
LINE_RE = re.compile(r"- \{name: (\w+), type: ([69]), value: (\S+)\}")
NUMBER_RE = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:[eE][+-]?\d+)?(?![\w.])")


def _digits(text: str) -> str:
    """The significant digits of a number's text (``-0.0150`` -> ``15``)."""
    return re.split("[eE]", text)[0].lstrip("-").replace(".", "").strip("0")


def float64_noise(text: str) -> bool:
    """Whether ``text`` is arithmetic noise around a short decimal: 13 or more significant
    digits within 1e-11 (relative) of a number of at most 8 (``0.27500000000024194``), where a
    real 17-digit value (``0.010379670201645347``, 60 / (2 pi 920)) is no closer than 1e-10."""
    x = float(text)
    if len(_digits(text)) < 13 or x == 0.0:
        return False
    return any(abs(float(f"{x:.{d}g}") - x) <= 1e-11 * abs(x) for d in range(1, 9))


def float32_not_shortest(text: str) -> bool:
    """Whether ``text`` is not the shortest text of its float32 (``0.1500000059604645``)."""
    single = np.float32(float(text))
    digits = len(_digits(text))
    if digits <= 1:
        return False
    shorter = format(float(single), f".{digits - 1}g")
    return bool(np.float32(float(shorter)) == single)


def negative_zero(text: str) -> bool:
    return float(text) == 0.0 and text.startswith("-")


def test_the_detectors_flag_the_old_forms() -> None:
    """The detectors below must be able to fail: each old form is flagged, real values not."""
    assert float64_noise("0.27500000000024194") and float64_noise("29.999999999970903")
    assert float64_noise("0.22979999999999998") and float64_noise("-34.323274999999995")
    assert not float64_noise("0.010379670201645347") and not float64_noise("0.238156986041")
    assert float32_not_shortest("0.1500000059604645")  # rosflight_io's saver's form
    assert float32_not_shortest("16.79999923706055") and float32_not_shortest("-11731.263671875")
    assert not float32_not_shortest("0.15") and not float32_not_shortest("-11731.264")
    assert negative_zero("-0") and negative_zero("-0.0") and not negative_zero("0.0")


@pytest.mark.parametrize("airframe", AIRFRAMES, ids=lambda p: p.stem)
def test_designed_files_are_shortest_exact_and_pass_check(
    airframe: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "designed.params"
    assert main(["design", str(airframe), "-o", str(out)]) == 0
    text = out.read_text(encoding="utf-8")
    entries = [LINE_RE.fullmatch(line) for line in text.splitlines()]
    assert entries and all(entries), text[:200]
    loaded = load_params(out)
    for m in entries:
        assert m is not None
        name, code, value = m[1], int(m[2]), m[3]
        assert not negative_zero(value), name
        if code == 9:
            assert not float32_not_shortest(value), (name, value)
            assert len(_digits(value)) <= 9, (name, value)
            assert value == real32_text(loaded.float_value(name)), name
    capsys.readouterr()
    assert main(["check", str(out)]) == 0
    assert "0 errors, 0 warnings" in capsys.readouterr().out


@pytest.mark.parametrize("airframe", AIRFRAMES, ids=lambda p: p.stem)
def test_converted_airframes_carry_no_noise(airframe: Path) -> None:
    text = airframe.read_text(encoding="utf-8")
    written = 0
    for fmt in FORMATS:
        try:
            conversion = convert_text(text, str(airframe), to=fmt)
        except FlightmixError:
            continue  # the format cannot hold this airframe (said in one line, tested elsewhere)
        written += 1
        for number, line in enumerate(conversion.text.splitlines(), start=1):
            body = line.split("#", 1)[0]
            for token in NUMBER_RE.findall(body):
                where = f"{fmt} line {number}: {line.strip()}"
                assert not negative_zero(token), where
                assert not float64_noise(token), where
                if fmt == "px4" and body.rstrip().endswith("\t9"):
                    assert not float32_not_shortest(token), where
    assert written >= 3


def test_negative_zero_and_zero_mix_alike(tmp_path: Path) -> None:
    """Writing a -0 as 0 changes nothing the firmware computes: every mixer entry that is 0
    made -0 gives the same outputs for any command."""
    out = tmp_path / "quad_x.params"
    assert (
        main(["design", str(ROOT / "examples" / "airframes" / "quad_x.yaml"), "-o", str(out)]) == 0
    )
    params = load_params(out)
    zeros = {n: -0.0 for n in params if n.startswith("PRI_MIXER_") and params[n] == 0.0}
    assert len(zeros) > 20
    signed = ParamSet(
        {**params.data, **zeros}, dict(params.type_codes), params.source, dict(params.lines)
    )
    rng = np.random.default_rng(20)
    a, b = Mixer(params), Mixer(signed)
    for u in rng.uniform(-30.0, 30.0, size=(200, 6)):
        ra, rb = a.mix(u), b.mix(u)
        assert np.array_equal(ra.raw, rb.raw) and np.array_equal(ra.pwm_us, rb.pwm_us)


# -- "did you mean" for canned mixer names ----------------------------------------------------
@pytest.mark.parametrize(
    ("argv", "suggestion"),
    [
        (["show", "quadx"], "'quad_x'"),
        (["show", "HEX_PLUSS"], "'HEX_PLUS'"),
        (["plot", "octo_y", "-o", "{tmp}/x.png"], "'octo_x'"),
        (["authority", "hexx"], "'hex_x'"),
        (["mix", "--mixer", "quad_y", "--u", "0,0,-10,0,0,0"], "'quad_x'"),
        (["params", "--mixer", "vtial", "-o", "{tmp}/p.yaml"], "'vtail'"),
        (["check", "{params}", "--airframe", "quadplus"], "'quad_plus'"),
    ],
)
def test_mistyped_mixer_names_get_a_suggestion(
    argv: list[str], suggestion: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    params = tmp_path / "p.params"
    params.write_text("- {name: PRIMARY_MIXER, type: 6, value: 2}\n", encoding="utf-8")
    args = [a.format(tmp=tmp_path, params=params) for a in argv]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert f"(did you mean {suggestion}" in err, err


@pytest.mark.parametrize("name", ["zzz", "quad_x.yaml", "frames/quad_x"])
def test_no_suggestion_for_names_far_from_any_mixer_or_for_file_names(
    name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["show", name]) == 2
    err = capsys.readouterr().err
    assert "did you mean" not in err and name in err


# -- rotor names: the same in authority's report and in the picture ---------------------------
def test_authority_names_rotors_as_the_picture_does(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from flightmix.plot._draw import render
    from flightmix.plot._source import load_source

    text = (ROOT / "examples" / "airframes" / "quad_x.yaml").read_text(encoding="utf-8")
    # rotors listed out of output order, one named: the index is the list's, not the output
    text = text.replace(
        "  - {output: 0, arm_m: 0.225, angle_deg: 45, spin: CCW}\n"
        "  - {output: 1, arm_m: 0.225, angle_deg: 135, spin: CW}\n",
        "  - {output: 1, arm_m: 0.225, angle_deg: 135, spin: CW}\n"
        "  - {name: front_right, output: 0, arm_m: 0.225, angle_deg: 45, spin: CCW}\n",
    )
    assert "front_right" in text
    airframe = tmp_path / "named.yaml"
    airframe.write_text(text, encoding="utf-8")
    assert main(["authority", str(airframe), "--failed", "0"]) in (0, 1)
    out = capsys.readouterr().out
    assert "motors: rotor0 (out 1), front_right (out 0), rotor2 (out 2), rotor3 (out 3)" in out
    assert "failed: front_right (out 0)" in out
    labels = sorted(r.label_text for r in render(load_source(str(airframe))).rotors)
    assert labels == ["front_right (out 0)", "rotor0 (out 1)", "rotor2 (out 2)", "rotor3 (out 3)"]
    assert "-0 " not in out and "-0\n" not in out

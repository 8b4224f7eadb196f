"""The studio's JSON API handlers (flightmix.studio._api), without HTTP: each gives what the
matching command gives, and bad input raises the command's one line with its field and line."""

from __future__ import annotations

import contextlib
import io
import json
import math
from pathlib import Path

import pytest
import yaml

pytest.importorskip("starlette")

from flightmix.check import check_text
from flightmix.cli import main
from flightmix.errors import FlightmixError, StudioRequestError
from flightmix.studio import _api

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = _api.example_texts()
HEX_X = EXAMPLES["hex_x"]
QUAD_X = EXAMPLES["quad_x"]


def edited(text: str, change: object) -> str:
    """The airframe ``text`` parsed, changed by ``change(data)``, as the page sends it."""
    data = yaml.safe_load(text)
    change(data)  # type: ignore[operator]
    return json.dumps(data, indent=1)


def reversed_spin(data: dict[str, object]) -> None:
    rotor = data["rotors"][0]  # type: ignore[index]
    rotor["spin"] = "CW" if rotor["spin"] == "CCW" else "CCW"


@pytest.fixture(scope="module")
def hex_design() -> dict[str, object]:
    return _api.design({"airframe": HEX_X})


@pytest.fixture(scope="module")
def quad_params() -> str:
    params = _api.design({"airframe": QUAD_X})["params"]
    assert isinstance(params, str)
    return params


def test_the_examples_are_the_example_files_and_the_package_ships_them() -> None:
    data = _api.examples()
    names = [a["name"] for a in data["airframes"]]
    expected = sorted(p.stem for p in (ROOT / "examples" / "airframes").glob("*.yaml"))
    expected.remove("roscopter_multirotor_frame_config")
    assert names == expected
    assert len(names) == 11
    for stem in names:  # examples/airframes/NAME.yaml is the package's file, not a copy
        link = ROOT / "examples" / "airframes" / f"{stem}.yaml"
        assert link.is_symlink() and not Path(str(link.readlink())).is_absolute()
        assert link.read_text(encoding="utf-8") == EXAMPLES[stem]
    hex_x = next(a for a in data["airframes"] if a["name"] == "hex_x")
    assert hex_x["title"] == "hex-x" and len(hex_x["airframe"]["rotors"]) == 6
    canned = {c["name"]: c for c in data["canned"]}
    assert canned["QUAD_X"]["id"] == 2 and canned["QUAD_X"]["airframe"] == "quad_x"
    assert "PRIMARY_MIXER" in canned["QUAD_X"]["params"]
    assert "hover" in [s["name"] for s in data["scenarios"]]
    assert data["board"] is None and data["files"] == []


def test_design_of_hex_x_drives_six_outputs_and_its_file_passes_check(
    hex_design: dict[str, object], tmp_path: Path
) -> None:
    matrix = hex_design["matrix"]
    assert isinstance(matrix, dict)
    assert matrix["outputs"] == [0, 1, 2, 3, 4, 5]
    assert matrix["inputs"] == ["Fx", "Fy", "Fz", "Qx", "Qy", "Qz"]
    assert len(matrix["values"]) == 6 and all(len(row) == 6 for row in matrix["values"])
    assert matrix["types"] == ["motor"] * 6
    hover = hex_design["hover_throttle"]
    assert isinstance(hover, list) and all(0.0 < h < 1.0 for h in hover)
    assert hex_design["refused"] is None and hex_design["findings"] == []
    assert hex_design["report"]["airframe"] == "hex-x"  # type: ignore[index]
    text = hex_design["params"]
    assert isinstance(text, str)
    report = check_text(text, "params.yaml", airframe=_api.airframe_of(HEX_X))
    assert not report.errors and not report.warnings
    saved = tmp_path / "hex.yaml"  # and the command passes the file the studio wrote
    saved.write_text(text, encoding="utf-8")
    assert (
        main(["check", str(saved), "--airframe", str(ROOT / "examples/airframes/hex_x.yaml")]) == 0
    )


def test_a_reversed_spin_is_an_error_of_the_designed_mixer(hex_design: dict[str, object]) -> None:
    answer = _api.check({"params": hex_design["params"], "airframe": edited(HEX_X, reversed_spin)})
    errors = [f["rule"] for f in answer["findings"] if f["severity"] == "error"]
    assert "airframe-spin-reversed" in errors
    assert answer["counts"]["error"] >= 1
    assert "error" in answer["summary"]
    clean = _api.check({"params": hex_design["params"], "airframe": HEX_X})
    assert clean["counts"] == {"error": 0, "warning": 0, "info": 0}


def test_a_degraded_design_is_refused_or_made_as_the_command_does() -> None:
    refused = _api.design({"airframe": HEX_X, "failed": [0]})
    assert refused["params"] is None and "give-up Qz" in refused["refused"]
    octo = _api.design({"airframe": EXAMPLES["octo_x"], "failed": [0]})
    assert octo["refused"] is None and octo["matrix"]["outputs"] == [1, 2, 3, 4, 5, 6, 7]
    found = [f for f in octo["findings"] if f["severity"] != "info"]
    assert found == []


def test_authority_of_hex_x_and_what_each_motor_failure_leaves() -> None:
    answer = _api.authority({"airframe": HEX_X})
    assert answer["hover"]["controllable"] is True
    assert set(answer["strategies"]) == {"firmware", "px4", "ardupilot", "betaflight", "optimal"}
    failures = answer["failures"]
    assert [f["output"] for f in failures] == [0, 1, 2, 3, 4, 5]
    # a hexacopter of alternating spins cannot hover under control after any one motor fails
    assert all(f["controllable"] is False and f["verdict"] for f in failures)


def test_authority_of_a_parameter_file(hex_design: dict[str, object]) -> None:
    answer = _api.authority({"params": hex_design["params"]})
    assert answer["target"] == "params.yaml" and len(answer["failures"]) == 6
    with pytest.raises(StudioRequestError, match="airframe: missing"):
        _api.authority({})


def test_hover_on_quad_x_flies_with_a_short_trace(quad_params: str) -> None:
    answer = _api.sim({"params": quad_params, "airframe": QUAD_X, "scenario": "hover",
                       "duration_s": 3})  # fmt: skip
    assert answer["verdict"] == "flew" and answer["flew"] is True
    assert answer["criteria"] and all(c["passed"] for c in answer["criteria"] if c["judged"])
    trace = answer["trace"]
    n = len(trace["t_s"])
    assert 2 <= n <= _api.MAX_TRACE_SAMPLES
    assert len(trace["attitude_deg"]) == n and len(trace["attitude_deg"][0]) == 3
    assert len(trace["position_ned_m"]) == n
    assert len(trace["outputs"]) == n and len(trace["outputs"][0]) == 4
    assert trace["output_names"] == ["rotor0", "rotor1", "rotor2", "rotor3"]


def test_a_scenario_file_flies_as_the_command_flies_it(quad_params: str, tmp_path: Path) -> None:
    """``scenario_text`` (a folder's scenario file, read by the page) flies as ``flightmix sim
    PARAMS --airframe A --scenario FILE --json`` does: same verdict, criteria and name."""
    source = ROOT / "examples" / "scenarios" / "roll-doublet.yaml"
    text = source.read_text(encoding="utf-8")
    answer = _api.sim({"params": quad_params, "airframe": QUAD_X, "scenario_text": text,
                       "scenario_file": "roll-doublet.yaml"})  # fmt: skip
    (tmp_path / "p.yaml").write_text(quad_params, encoding="utf-8")
    (tmp_path / "a.yaml").write_text(QUAD_X, encoding="utf-8")
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        main(["sim", str(tmp_path / "p.yaml"), "--airframe", str(tmp_path / "a.yaml"),
              "--scenario", str(source), "--json"])  # fmt: skip
    command = json.loads(out.getvalue())
    assert answer["scenario"] == command["scenario"] == "roll-doublet"
    assert answer["verdict"] == command["verdict"]
    assert [c["name"] for c in answer["criteria"]] == [c["name"] for c in command["criteria"]]
    assert [c["value"] for c in answer["criteria"]] == [c["value"] for c in command["criteria"]]
    # a wrong file is the command's one line, naming the file, its line and the field
    bad = text.replace("duration_s: 10", "duration_s: -3")
    with pytest.raises(FlightmixError) as caught:
        _api.sim({"params": quad_params, "airframe": QUAD_X, "scenario_text": bad,
                  "scenario_file": "mine.yaml"})  # fmt: skip
    body = _api.error_body(caught.value)
    assert body["error"].startswith("mine.yaml:4: duration_s: ")
    assert (body["field"], body["line"]) == ("duration_s", 4)


def test_a_mass_the_rotors_cannot_lift_does_not_take_off(quad_params: str) -> None:
    heavy = edited(QUAD_X, lambda d: d.update(mass_kg=40))
    answer = _api.sim({"params": quad_params, "airframe": heavy, "duration_s": 2})
    assert answer["verdict"] == "did-not-take-off" and answer["flew"] is False
    assert "not flown" in answer["reason"]


def test_a_reversed_spin_is_refused_before_flying(quad_params: str) -> None:
    with pytest.raises(StudioRequestError) as caught:
        _api.sim({"params": quad_params, "airframe": edited(QUAD_X, reversed_spin),
                  "duration_s": 2})  # fmt: skip
    body = _api.error_body(caught.value)
    assert "preflight check" in body["error"] and "not flown" in body["error"]
    assert "airframe-spin-reversed" in [f["rule"] for f in body["findings"]]


def test_monte_carlo_counts_its_verdicts(quad_params: str) -> None:
    answer = _api.sim({"params": quad_params, "airframe": QUAD_X, "duration_s": 2,
                       "monte_carlo": 2, "seed": 1})  # fmt: skip
    assert answer["n"] == 2 and sum(answer["verdicts"].values()) == 2
    assert "worst" in answer and "failures" in answer
    with pytest.raises(FlightmixError, match="monte_carlo"):
        _api.sim({"params": quad_params, "airframe": QUAD_X, "monte_carlo": 501})


def test_bad_airframe_text_names_its_field_and_line() -> None:
    bad = edited(HEX_X, lambda d: d["rotors"][2].update(spin="sideways"))
    with pytest.raises(FlightmixError) as caught:
        _api.airframe({"airframe": bad})
    body = _api.error_body(caught.value)
    assert body["field"] == "rotors[2].spin"
    assert isinstance(body["line"], int) and "sideways" in bad.splitlines()[body["line"] - 1]
    assert body["error"].startswith(f"airframe:{body['line']}: rotors[2].spin: ")
    with pytest.raises(FlightmixError) as caught:
        _api.design({"airframe": edited(HEX_X, lambda d: d.update(mass_kg=-1))})
    assert _api.error_body(caught.value)["field"] == "mass_kg"
    # a field that is missing has no line: the field is still named, not the pseudo file name
    missing = edited(HEX_X, lambda d: d.pop("battery_max_v"))
    with pytest.raises(FlightmixError) as caught:
        _api.airframe({"airframe": missing})
    body = _api.error_body(caught.value)
    assert body["error"].startswith("airframe: battery_max_v: missing")
    assert (body["field"], body["line"]) == ("battery_max_v", None)
    with pytest.raises(FlightmixError) as caught:
        _api.design({"airframe": "{bad"})
    assert _api.error_body(caught.value)["field"] is None


@pytest.mark.parametrize(
    ("body", "words"),
    [
        ({}, "airframe: missing"),
        ({"airframe": 3}, "airframe: expected text"),
        ({"airframe": HEX_X, "failed": "0"}, "failed: expected a list"),
        ({"airframe": HEX_X, "failed": [12]}, "not a mixer output"),
        ({"airframe": HEX_X, "give_up": ["Qx"]}, "give_up"),
        ({"airframe": HEX_X, "board": "nope"}, "board: expected one of"),
    ],
)
def test_wrong_fields_are_one_line_errors(body: dict[str, object], words: str) -> None:
    with pytest.raises(StudioRequestError, match=words):
        _api.design(body)


def test_the_airframe_layout_is_the_top_view() -> None:
    answer = _api.airframe({"airframe": EXAMPLES["quadplane"]})
    layout = answer["layout"]
    assert [r["output"] for r in layout["rotors"]] == [0, 1, 2, 3, 8]
    assert layout["rotors"][0]["name"] == layout["rotors"][0]["label"] == "lift_fr"
    hex_rotor = _api.airframe({"airframe": HEX_X})["layout"]["rotors"][0]
    assert (hex_rotor["name"], hex_rotor["label"]) == ("rotor 1", "rotor0")
    assert [s["name"] for s in layout["surfaces"]] == ["aileron", "elevator", "rudder"]
    assert layout["span_m"] > 0.35 and layout["cg"] == [0.0, 0.0]
    assert answer["airframe"]["name"] == "quadplane"


def test_numbers_that_are_not_finite_become_null() -> None:
    import numpy as np

    data = _api.finite_object({"a": [1.0, math.nan, np.float64(math.inf)], "b": np.arange(2)})
    assert data == {"a": [1.0, None, None], "b": [0, 1]}
    json.dumps(data, allow_nan=False)

"""flightmix.firmware._param_diff and ``flightmix diff`` on real parameter files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from flightmix import cli
from flightmix.firmware._canned import CANNED_NAMES, canned_mixer
from flightmix.firmware._param_diff import diff_params, plan_load, push_order
from flightmix.firmware._param_effects import same_value
from flightmix.firmware._selection import selection_params
from flightmix.params import load_params
from flightmix.params._paramset import ParamSet

ROOT = Path(__file__).resolve().parents[2]
QUAD_X = ROOT / "examples" / "params" / "quad_x.yaml"
VTAIL = ROOT / "examples" / "params" / "vtail-board.yaml"
SAVED = ROOT / "tests" / "data" / "example-saved-params-vtail.yaml"


def test_same_file_changes_nothing(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["diff", str(SAVED), str(SAVED)]) == 0
    assert "changes nothing" in capsys.readouterr().out
    assert diff_params(load_params(VTAIL), load_params(VTAIL)).same


def test_quad_file_onto_a_vtail_board() -> None:
    d = diff_params(load_params(VTAIL), load_params(QUAD_X))
    changes = {c.name: c for c in d.changes}
    assert (changes["PRIMARY_MIXER"].before, changes["PRIMARY_MIXER"].after) == (10, 2)
    assert changes["PRI_MIXER_2_0"].after == -1.0
    assert d.mixer.primary == (10, 2) and d.mixer.secondary is None
    assert d.mixer.primary_matrix is not None
    assert d.mixer.primary_matrix.outputs == (0, 1, 2, 3, 4)  # 0-3 motors now, 4 no throttle
    assert set(d.mixer.primary_matrix.axes) == {"Fx", "Fz", "Qx", "Qy", "Qz"}
    assert d.mixer.header_outputs == (0, 1, 2, 3, 4)
    # only the names of the file change: everything else of the board is kept
    assert set(changes) <= set(load_params(QUAD_X))


def test_primary_entry_mirrors_into_the_secondary() -> None:
    board = load_params(QUAD_X)
    d = diff_params(board, ParamSet.from_mapping({"PRI_MIXER_4_2": 0.25}))
    assert [(c.name, c.cause) for c in d.changes] == [
        ("PRI_MIXER_4_2", None),
        ("SEC_MIXER_4_2", "mirror of PRI_MIXER_4_2"),
    ]
    # with a valid secondary there is no mirror
    board2 = board.updated({"SECONDARY_MIXER": 2})
    d2 = diff_params(board2, ParamSet.from_mapping({"PRI_MIXER_4_2": 0.25}))
    assert [c.name for c in d2.changes] == ["PRI_MIXER_4_2"]


def test_canned_primary_overwrites_the_matrix_of_a_board() -> None:
    d = diff_params(load_params(VTAIL), ParamSet.from_mapping({"PRIMARY_MIXER": 2}))
    causes = {c.name: c.cause for c in d.changes}
    assert causes["PRIMARY_MIXER"] is None
    assert causes["PRI_MIXER_3_0"] == "PRIMARY_MIXER = 2 re-initialises the mixer"
    quad = canned_mixer("quad_x").matrix
    after = {c.name: c.after for c in d.changes}
    assert after["PRI_MIXER_3_0"] == float(quad[3, 0])
    assert after["SEC_MIXER_3_0"] == float(quad[3, 0])  # the secondary is invalid: mirrored


@pytest.mark.parametrize("name", CANNED_NAMES)
def test_every_canned_file_loads_exactly_onto_any_board(name: str) -> None:
    file = selection_params(canned_mixer(name))
    for board in (ParamSet.defaults(), load_params(VTAIL), load_params(QUAD_X)):
        plan = plan_load(dict(board), dict(file))
        assert not plan.unreachable
        assert all(same_value(plan.final[n], v) for n, v in file.items())
        sent = [s.name for s in plan.steps]
        assert sent == sorted(sent, key=push_order)  # one pass in push order suffices


def test_names_the_board_lacks_are_reported(tmp_path: Path) -> None:
    f = tmp_path / "extra.yaml"
    f.write_text("- {name: MIXER, type: 6, value: 2}\n")
    d = diff_params(load_params(SAVED), load_params(f))
    assert d.not_on_board == ("MIXER",) and not d.changes and not d.same
    assert cli.main(["diff", str(SAVED), str(f)]) == 1


def test_json_output(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["diff", str(VTAIL), str(QUAD_X), "--json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["same"] is False
    assert data["mixer"]["primary_mixer"] == [10, 2]
    assert {"name", "before", "after", "cause"} == set(data["changes"][0])


def test_text_output_is_a_labelled_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["diff", str(VTAIL), str(QUAD_X)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[1].split() == ["parameter", "before", "after", "cause"]
    assert any(line.split()[:3] == ["PRIMARY_MIXER", "10", "2"] for line in out)
    mixer = out[out.index("mixer:") + 1 :]
    assert mixer[0] == "  PRIMARY_MIXER 10 -> 2"
    assert mixer[1] == "  header (type/PWM) of outputs 0, 1, 2, 3, 4"
    assert mixer[2].startswith("  primary matrix: 17 entries, outputs 0, 1, 2, 3, 4, axes Fx")


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("- {name: PRIMARY_MIXER, type: 9, value: 2}\n", "PRIMARY_MIXER: type 9"),
        ("- {name: PRIMARY_MIXER, type: 6, value: 2.5}\n", "expected an integer"),
        ("- [unclosed\n", "bad.yaml"),
        ("name: PRIMARY_MIXER\n", "expected a list"),
    ],
)
def test_malformed_input_is_one_line_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, needle: str
) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    assert cli.main(["diff", str(SAVED), str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("flightmix: error: ") and err.count("\n") == 1 and needle in err
    assert cli.main(["diff", str(bad), str(SAVED)]) == 2
    assert cli.main(["diff", str(tmp_path / "missing.yaml"), str(SAVED)]) == 2

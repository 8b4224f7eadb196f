"""Tests of flightmix.params._paramfile: reading and writing rosflight_io parameter files."""

from __future__ import annotations

import math
import pathlib
import re
import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flightmix.errors import OutputExistsError, ParamError, ParamFileError
from flightmix.params import dumps_params, load_params, loads_params, save_params
from flightmix.params._paramfile import real32_text
from flightmix.params._paramset import ParamSet
from flightmix.params._schema import INT32_MAX, INT32_MIN, SCHEMA

DATA = pathlib.Path(__file__).parent.parent / "data"
EXAMPLE = DATA / "example-saved-params-vtail.yaml"

#: One saved line, parsed independently of the code under test.
LINE_RE = re.compile(r"- \{name: (\w+), type: ([69]), value: (\S+)\}")

F32 = np.finfo(np.float32)
FLOAT32_SPECIAL = [
    float(F32.max),
    -float(F32.max),
    float(F32.smallest_normal),
    -float(F32.smallest_normal),
    float(F32.smallest_subnormal),
    -float(F32.smallest_subnormal),
    # the largest subnormal
    float(np.float32(F32.smallest_normal) - np.float32(F32.smallest_subnormal)),
    0.0,
    -0.0,
    float(np.float32(1e20)),
    float(np.float32(1e-5)),
    float(np.float32(0.15)),
    16777216.0,
    float(np.float32(16777217.0)),
]


def _example_entries() -> list[tuple[int, str, int, str]]:
    """(line, name, type, value text) of every line of the example file."""
    out = []
    for number, line in enumerate(EXAMPLE.read_text(encoding="utf-8").splitlines(), start=1):
        m = LINE_RE.fullmatch(line)
        assert m, line
        out.append((number, m[1], int(m[2]), m[3]))
    return out


def _bits(x: int | float) -> tuple[type, bytes]:
    if isinstance(x, float):
        return float, struct.pack("<d", x)
    return int, str(x).encode()


def _assert_bit_identical(a: ParamSet, b: ParamSet) -> None:
    assert a == b
    assert dict(a.type_codes) == dict(b.type_codes)
    for name in a:
        assert _bits(a[name]) == _bits(b[name]), name


def _unsigned_zeros(p: ParamSet) -> ParamSet:
    """``p`` with each float zero as +0: what writing it and reading it back gives."""
    data = {k: (0.0 if isinstance(v, float) and v == 0.0 else v) for k, v in p.data.items()}
    return ParamSet(data, dict(p.type_codes))


def _shortest(text: str) -> str:
    """The shortest decimal text of the float32 a saved line's value text holds."""
    return real32_text(float(text))


def _write(tmp_path: pathlib.Path, text: str, name: str = "params.yaml") -> pathlib.Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


# -- the example file -------------------------------------------------------------------------
def test_example_reads_whole_board() -> None:
    p = load_params(EXAMPLE)
    assert len(p) == 333
    assert set(p) == set(SCHEMA)
    assert p.source == str(EXAMPLE)
    assert p.unknown_names() == []


def test_example_values_and_types_match_file_text() -> None:
    p = load_params(EXAMPLE)
    for line, name, code, text in _example_entries():
        assert p.type_code(name) == code == SCHEMA[name].type_code
        assert p.lines[name] == line
        value = p[name]
        if code == 6:
            assert type(value) is int
            assert value == int(text)
        else:
            assert type(value) is float
            assert value == float(np.float32(float(text)))
            # the saver wrote the float32 value widened to double, with 16 significant digits
            assert format(value, ".16g") == text


def test_example_spot_values() -> None:
    """A few entries compared with their line of the file."""
    p = load_params(EXAMPLE)
    entries = {name: (code, text) for _, name, code, text in _example_entries()}
    for name in ["RC_ARM_THRESHOLD", "PRIMARY_MIXER", "BAUD_RATE", "MOTOR_KV", "BATT_VOLT_MAX"]:
        code, text = entries[name]
        shown = text if code == 6 else _shortest(text)
        assert dumps_params(ParamSet({name: p[name]}, {name: code})) == (
            f"- {{name: {name}, type: {code}, value: {shown}}}\n"
        )
    assert isinstance(p["PRIMARY_MIXER"], int)
    assert isinstance(p["RC_ARM_THRESHOLD"], float)


def test_example_round_trip_keeps_every_value_and_the_saver_layout() -> None:
    """A saved board read and written again is the same file, byte for byte (each unchanged
    value keeps its text); the same values without their texts are written in the shortest
    form, with the same bits."""
    p = load_params(EXAMPLE)
    assert dumps_params(p) == EXAMPLE.read_text(encoding="utf-8")
    fresh = ParamSet.from_mapping({n: p[n] for n in p})  # the values alone, no file texts
    text = dumps_params(fresh)
    expected = "".join(
        f"- {{name: {n}, type: {c}, value: {t if c == 6 else _shortest(t)}}}\n"
        for _, n, c, t in _example_entries()
    )
    assert text == expected
    assert "0.1500000059604645" in EXAMPLE.read_text(encoding="utf-8")
    assert "0.1500000059604645" not in text and "value: 0.15}" in text
    _assert_bit_identical(loads_params(text), p)


def test_a_changed_value_is_written_shortest_the_others_keep_their_text() -> None:
    p = load_params(EXAMPLE)
    name = next(n for n in p if p.texts.get(n) == "0.1500000059604645")
    changed = dumps_params(p.updated({name: 0.25})).splitlines()
    original = EXAMPLE.read_text(encoding="utf-8").splitlines()
    diff = [(a, b) for a, b in zip(original, changed, strict=True) if a != b]
    assert diff == [(f"- {{name: {name}, type: 9, value: 0.1500000059604645}}",
                     f"- {{name: {name}, type: 9, value: 0.25}}")]  # fmt: skip


def test_example_is_in_plain_string_order() -> None:
    names = [name for _, name, _, _ in _example_entries()]
    assert names == sorted(names)


def test_save_params_writes_example_bytes(tmp_path: pathlib.Path) -> None:
    out = tmp_path / "saved.yaml"
    save_params(load_params(EXAMPLE), out)
    assert out.read_text(encoding="utf-8") == EXAMPLE.read_text(encoding="utf-8")
    _assert_bit_identical(load_params(out), load_params(EXAMPLE))


# -- styles -------------------------------------------------------------------------------------
def test_block_style_with_comments_reads_like_flow_style() -> None:
    entries = _example_entries()[:40]
    block = ["# parameters for the V-tail   ", ""]
    for _, name, code, text in entries:
        block += [f"- name: {name}  # a comment", f"  type: {code}", f"  value: {text}", ""]
    block_text = "\n".join(block)
    flow_text = "".join(f"- {{name: {n}, type: {c}, value: {t}}}\n" for _, n, c, t in entries)
    from_block = loads_params(block_text, "block.yaml")
    _assert_bit_identical(from_block, loads_params(flow_text))
    first_name = entries[0][1]
    assert from_block.lines[first_name] == 3
    assert from_block.lines[entries[1][1]] == 7


def test_mixed_styles_and_crlf() -> None:
    text = (
        "- {name: PRIMARY_MIXER, type: 6, value: 10}\r\n"
        "- name: MOTOR_IDLE_THR\r\n  type: 9\r\n  value: 0.15\r\n"
    )
    p = loads_params(text)
    assert p["PRIMARY_MIXER"] == 10
    assert p["MOTOR_IDLE_THR"] == float(np.float32(0.15))
    assert p.lines == {"PRIMARY_MIXER": 1, "MOTOR_IDLE_THR": 2}


@pytest.mark.parametrize("text", ["", "\n", "# nothing here\n", "[]\n", "--- []\n"])
def test_empty_files_give_empty_set(text: str) -> None:
    p = loads_params(text, "empty.yaml")
    assert len(p) == 0
    assert p.source == "empty.yaml"


def test_empty_set_writes_empty_list_that_reads_back() -> None:
    assert dumps_params(ParamSet.empty()) == "[]\n"
    assert len(loads_params(dumps_params(ParamSet.empty()))) == 0


# -- number text --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("1e+20", 1e20),
        ("1e20", 1e20),
        ("1E-05", 1e-5),
        ("1e-05", 1e-5),
        (".5", 0.5),
        ("5.", 5.0),
        ("+2", 2.0),
        ("25", 25.0),
        ("0.15", 0.15),
        ("3.402823466385289e+38", float(F32.max)),  # what the saver writes for FLT_MAX
        ("1e-50", 0.0),  # underflows to zero on the board as well
    ],
)
def test_float_text_reads_as_float32(text: str, expected: float) -> None:
    p = loads_params(f"- {{name: MOTOR_IDLE_THR, type: 9, value: {text}}}")
    value = p["MOTOR_IDLE_THR"]
    assert type(value) is float
    assert value == float(np.float32(expected))


def test_negative_zero_keeps_its_sign_as_float_and_is_zero_as_int() -> None:
    p = loads_params(
        "- {name: MOTOR_IDLE_THR, type: 9, value: -0}\n- {name: PRIMARY_MIXER, type: 6, value: -0}"
    )
    assert math.copysign(1.0, p["MOTOR_IDLE_THR"]) == -1.0
    assert p["PRIMARY_MIXER"] == 0
    assert type(p["PRIMARY_MIXER"]) is int
    # written as 0: the firmware computes the same with either zero; no "-0" in a file
    assert "value: 0}" in dumps_params(p).splitlines()[0]
    assert "-0" not in dumps_params(p)


@pytest.mark.parametrize(("text", "expected"), [("4.0", 4), ("1e3", 1000), ("-1", -1)])
def test_whole_number_text_is_an_integer(text: str, expected: int) -> None:
    """rosflight_io reads every value as a double, so 4.0 sets an INT32 to 4."""
    p = loads_params(f"- {{name: PRIMARY_MIXER, type: 6, value: {text}}}")
    assert p["PRIMARY_MIXER"] == expected
    assert type(p["PRIMARY_MIXER"]) is int


def test_int32_extremes() -> None:
    text = (
        f"- {{name: BAUD_RATE, type: 6, value: {INT32_MAX}}}\n"
        f"- {{name: PRIMARY_MIXER, type: 6, value: {INT32_MIN}}}\n"
    )
    p = loads_params(text)
    assert p["BAUD_RATE"] == INT32_MAX
    assert p["PRIMARY_MIXER"] == INT32_MIN
    assert dumps_params(p) == "".join(sorted(text.splitlines(keepends=True)))


# -- errors -------------------------------------------------------------------------------------
ERROR_CASES = [
    # (id, text, line, words that must appear in the message)
    ("malformed", "- {name: RC_F_AXIS, type: 6, value: 2}\n- {name: X type: 6}\n", 2,
     ["malformed YAML"]),
    ("unclosed", "- {name: RC_F_AXIS, type: 6, value: 2\n", 2, ["malformed YAML"]),
    ("not a list", "PRIMARY_MIXER: 10\n", 1, ["expected a list"]),
    ("scalar top level", "\n\nhello\n", 3, ["expected a list"]),
    ("entry not a mapping", "- {name: RC_F_AXIS, type: 6, value: 2}\n- RC_F_AXIS\n", 2,
     ["entry 2", "expected a mapping"]),
    ("entry is a list", "- [PRIMARY_MIXER, 6, 10]\n", 1, ["entry 1", "expected a mapping"]),
    ("missing value", "- {name: PRIMARY_MIXER, type: 6}\n", 1,
     ["PRIMARY_MIXER", "missing key 'value'"]),
    ("missing type and value", "\n- name: PRIMARY_MIXER\n", 2,
     ["PRIMARY_MIXER", "missing keys 'type', 'value'"]),
    ("missing name", "- {type: 6, value: 1}\n", 1, ["entry 1", "missing key 'name'"]),
    ("extra key", "- {name: PRIMARY_MIXER, type: 6, value: 10, comment: vtail}\n", 1,
     ["PRIMARY_MIXER", "unexpected key 'comment'"]),
    ("repeated key", "- {name: PRIMARY_MIXER, type: 6, value: 10, value: 11}\n", 1,
     ["entry 1", "key 'value' given twice"]),
    ("name not a string", "- {name: 315, type: 6, value: 10}\n", 1,
     ["entry 1", "name must be a string", "315"]),
    ("name is a list", "- {name: [PRIMARY_MIXER], type: 6, value: 10}\n", 1,
     ["entry 1", "name must be a string"]),
    ("type code 5", "- {name: PRIMARY_MIXER, type: 5, value: 10}\n", 1,
     ["PRIMARY_MIXER", "type 5 (UINT32)", "6 = INT32, 9 = REAL32"]),
    ("type code text", "- {name: PRIMARY_MIXER, type: int, value: 10}\n", 1,
     ["PRIMARY_MIXER", "type must be 6 (INT32) or 9 (REAL32)"]),
    ("type disagrees with board", "- {name: PRIMARY_MIXER, type: 9, value: 10}\n", 1,
     ["PRIMARY_MIXER: type 9 (REAL32) but the board stores it as 6 (INT32)"]),
    ("float stored as int", "- {name: MOTOR_IDLE_THR, type: 6, value: 0}\n", 1,
     ["MOTOR_IDLE_THR: type 6 (INT32) but the board stores it as 9 (REAL32)"]),
    ("not an integer", "\n" * 11 + "- {name: PRI_MIXER_OUT_3, type: 6, value: 4.2}\n", 12,
     ["PRI_MIXER_OUT_3: expected an integer, got 4.2"]),
    ("int too large", "- {name: BAUD_RATE, type: 6, value: 2147483648}\n", 1,
     ["BAUD_RATE", "int32", "2147483648"]),
    ("float too large", "- {name: MOTOR_KV, type: 9, value: 1e39}\n", 1,
     ["MOTOR_KV", "float32", "1e39"]),
    ("float text", "- {name: MOTOR_KV, type: 9, value: fast}\n", 1,
     ["MOTOR_KV", "expected a number", "fast"]),
    ("empty value", "- {name: MOTOR_KV, type: 9, value: }\n", 1,
     ["MOTOR_KV", "expected a number"]),
    ("value is a list", "- {name: MOTOR_KV, type: 9, value: [1, 2]}\n", 1,
     ["MOTOR_KV", "expected a number", "a list"]),
    ("bool value", "- {name: ARM_SPIN_MOTORS, type: 6, value: true}\n", 1,
     ["ARM_SPIN_MOTORS", "expected an integer"]),
    ("duplicate", "- {name: PRIMARY_MIXER, type: 6, value: 10}\n"
     "- {name: RC_F_AXIS, type: 6, value: 2}\n"
     "- {name: PRIMARY_MIXER, type: 6, value: 11}\n", 3,
     ["PRIMARY_MIXER: also defined at line 1; rosflight_io would silently apply the last"]),
    ("duplicate unknown", "- {name: OLD, type: 6, value: 1}\n- name: OLD\n  type: 6\n  value: 1\n",
     2, ["OLD: also defined at line 1"]),
    ("block value line", "- name: MOTOR_KV\n  type: 9\n  value: lots\n", 3, ["MOTOR_KV"]),
    ("block type line", "- name: MOTOR_KV\n  type: 6\n  value: 1\n", 2, ["MOTOR_KV"]),
    ("unknown name bad value", "- {name: OLD_PARAM, type: 6, value: 0.5}\n", 1,
     ["OLD_PARAM: expected an integer, got 0.5"]),
    ("unknown name bad type", "- {name: OLD_PARAM, type: 10, value: 0.5}\n", 1,
     ["OLD_PARAM", "type 10 (REAL64)"]),
]  # fmt: skip


@pytest.mark.parametrize(
    ("text", "line", "words"), [c[1:] for c in ERROR_CASES], ids=[c[0] for c in ERROR_CASES]
)
def test_errors_name_file_line_and_parameter(
    tmp_path: pathlib.Path, text: str, line: int, words: list[str]
) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(ParamFileError) as info:
        load_params(path)
    message = str(info.value)
    assert message.startswith(f"{path}:{line}: "), message
    assert "\n" not in message
    for word in words:
        assert word in message, message


def test_error_message_of_loads_uses_source_name() -> None:
    with pytest.raises(ParamFileError) as info:
        loads_params("- {name: PRI_MIXER_OUT_3, type: 6, value: 4.2}", "params.yaml")
    assert str(info.value) == "params.yaml:1: PRI_MIXER_OUT_3: expected an integer, got 4.2"


def test_type_mismatch_message_exact() -> None:
    with pytest.raises(ParamFileError) as info:
        loads_params("- {name: PRIMARY_MIXER, type: 9, value: 10}", "params.yaml")
    assert str(info.value).startswith(
        "params.yaml:1: PRIMARY_MIXER: type 9 (REAL32) but the board stores it as 6 (INT32)"
    )


@pytest.mark.parametrize(
    "text", [".nan", ".NaN", "nan", ".inf", "-.inf", "+.inf", "inf", "-Infinity"]
)
def test_non_finite_values_are_rejected(text: str) -> None:
    with pytest.raises(ParamFileError) as info:
        loads_params(f"- {{name: MOTOR_KV, type: 9, value: {text}}}", "p.yaml")
    assert str(info.value) == f"p.yaml:1: MOTOR_KV: expected a finite number, got {text}"


def test_malformed_yaml_error_is_one_line_with_mark_line() -> None:
    text = "- {name: A, type: 6, value: 1}\n- {name: B, type: 6, value: 2\n- {name: C}\n"
    with pytest.raises(ParamFileError) as info:
        loads_params(text, "p.yaml")
    message = str(info.value)
    assert re.match(r"p\.yaml:\d+: malformed YAML: ", message)
    assert "\n" not in message


def test_control_character_is_malformed_yaml() -> None:
    with pytest.raises(ParamFileError, match=r"^p\.yaml:2: malformed YAML: .*#x0000"):
        loads_params("- {name: A, type: 6, value: 1}\n- {name: B\x00}\n", "p.yaml")


def test_unreadable_file(tmp_path: pathlib.Path) -> None:
    missing = tmp_path / "missing.yaml"
    with pytest.raises(ParamFileError) as info:
        load_params(missing)
    assert str(info.value).startswith(f"{missing}: cannot read: ")
    assert "No such file" in str(info.value)
    with pytest.raises(ParamFileError, match="cannot read"):
        load_params(tmp_path)


def test_non_utf8_file(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "latin1.yaml"
    path.write_bytes(b"# caf\xe9\n- {name: PRIMARY_MIXER, type: 6, value: 1}\n")
    with pytest.raises(ParamFileError, match=r"cannot read: not UTF-8"):
        load_params(path)


def test_param_file_error_is_a_param_error() -> None:
    with pytest.raises(ParamError):
        loads_params("- 1")


# -- unknown names ------------------------------------------------------------------------------
def test_unknown_names_are_kept_and_written_back(tmp_path: pathlib.Path) -> None:
    text = (
        "- {name: PRIMARY_MIXER, type: 6, value: 10}\n"
        "- {name: MIXER, type: 6, value: 2}\n"
        "- {name: OLD_FLOAT_PARAM, type: 9, value: 1}\n"
        "- {name: MOTOR_IDLE_THR, type: 9, value: 0.15}\n"
    )
    p = loads_params(text, "p.yaml")
    assert sorted(p.unknown_names()) == ["MIXER", "OLD_FLOAT_PARAM"]
    assert p["MIXER"] == 2 and type(p["MIXER"]) is int
    assert p["OLD_FLOAT_PARAM"] == 1.0 and type(p["OLD_FLOAT_PARAM"]) is float
    assert p.type_code("MIXER") == 6
    assert p.type_code("OLD_FLOAT_PARAM") == 9
    assert p.lines == {"PRIMARY_MIXER": 1, "MIXER": 2, "OLD_FLOAT_PARAM": 3, "MOTOR_IDLE_THR": 4}
    assert dumps_params(p) == (
        "- {name: MIXER, type: 6, value: 2}\n"
        "- {name: MOTOR_IDLE_THR, type: 9, value: 0.15}\n"
        "- {name: OLD_FLOAT_PARAM, type: 9, value: 1}\n"
        "- {name: PRIMARY_MIXER, type: 6, value: 10}\n"
    )
    out = tmp_path / "out.yaml"
    save_params(p, out)
    _assert_bit_identical(load_params(out), p)


@pytest.mark.parametrize("name", ["null", "yes", "True", "a,b", "x: y", "{x}", "- x", "#x", "é"])
def test_awkward_unknown_names_are_quoted_and_read_back(name: str) -> None:
    p = ParamSet({name: 1}, {name: 6})
    text = dumps_params(p)
    assert text.startswith('- {name: "')
    _assert_bit_identical(loads_params(text), p)


# -- writing ------------------------------------------------------------------------------------
def test_dumps_format_of_floats() -> None:
    cases = {"MOTOR_IDLE_THR": 0.15, "BATT_VOLT_MAX": 25.0, "MOTOR_KV": 0.0, "PROP_CT": -0.0}
    p = ParamSet.from_mapping(cases)
    lines = dumps_params(p).splitlines()
    assert lines == [
        "- {name: BATT_VOLT_MAX, type: 9, value: 25}",
        "- {name: MOTOR_IDLE_THR, type: 9, value: 0.15}",
        "- {name: MOTOR_KV, type: 9, value: 0}",
        "- {name: PROP_CT, type: 9, value: 0}",
    ]


@pytest.mark.parametrize("x", FLOAT32_SPECIAL)
def test_dumps_float_is_shortest_and_reads_back(x: float) -> None:
    p = ParamSet({"MOTOR_KV": x}, {"MOTOR_KV": 9})
    text = dumps_params(p)
    value = LINE_RE.fullmatch(text.rstrip("\n"))
    assert value is not None
    shown = value[3]
    digits = shown.split("e")[0].lstrip("-").replace(".", "").strip("0")
    assert len(digits) <= 9 and shown != "-0"  # a float32 needs at most 9 digits
    # no shorter text gives the same float32 (the shortest round-trip form)
    if len(digits) > 1:
        shorter = format(x, f".{len(digits) - 1}g")
        assert np.float32(float(shorter)) != np.float32(x), shown
    _assert_bit_identical(loads_params(text), _unsigned_zeros(p))


def test_dumps_exponent_forms() -> None:
    p = ParamSet.from_mapping({"MOTOR_KV": 1e20, "PROP_CQ": 1e-5})
    text = dumps_params(p)
    assert "value: 1e+20}" in text
    assert "value: 1e-05}" in text
    _assert_bit_identical(loads_params(text), p)


def test_dumps_rejects_invalid_sets() -> None:
    with pytest.raises(ParamError, match="PRIMARY_MIXER"):
        dumps_params(ParamSet({"PRIMARY_MIXER": 4.5}, {"PRIMARY_MIXER": 6}))
    with pytest.raises(ParamError, match="X: type code 7"):
        dumps_params(ParamSet({"X": 1}, {"X": 7}))
    with pytest.raises(ParamError, match="ARM_SPIN_MOTORS"):
        dumps_params(ParamSet({"ARM_SPIN_MOTORS": True}, {"ARM_SPIN_MOTORS": 6}))


def test_save_refuses_existing_file_and_overwrites_with_force(tmp_path: pathlib.Path) -> None:
    out = tmp_path / "params.yaml"
    out.write_text("old\n", encoding="utf-8")
    p = ParamSet.from_mapping({"PRIMARY_MIXER": 10})
    with pytest.raises(OutputExistsError, match="exists; pass force=True to overwrite"):
        save_params(p, out)
    assert out.read_text(encoding="utf-8") == "old\n"
    save_params(p, out, force=True)
    assert out.read_text(encoding="utf-8") == "- {name: PRIMARY_MIXER, type: 6, value: 10}\n"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["params.yaml"]


def test_save_of_invalid_set_writes_nothing(tmp_path: pathlib.Path) -> None:
    out = tmp_path / "params.yaml"
    with pytest.raises(ParamError):
        save_params(ParamSet({"X": 1}, {"X": 7}), out)
    assert list(tmp_path.iterdir()) == []


# -- properties ---------------------------------------------------------------------------------
INT_NAMES = sorted(n for n, s in SCHEMA.items() if s.kind == "int")
FLOAT_NAMES = sorted(n for n, s in SCHEMA.items() if s.kind == "float")

int_values = st.one_of(
    st.integers(INT32_MIN, INT32_MAX),
    st.sampled_from([INT32_MIN, INT32_MAX, 0, -1, 1, 2**24 + 1, -(2**31) + 1]),
)
float_values = st.one_of(
    st.floats(width=32, allow_nan=False, allow_infinity=False),
    st.floats(width=32, allow_subnormal=True,  # subnormals and tiny normals
              min_value=-float(F32.smallest_normal) * 4, max_value=float(F32.smallest_normal) * 4),
    st.sampled_from(FLOAT32_SPECIAL),
)  # fmt: skip


@st.composite
def board_param_sets(draw: st.DrawFn) -> ParamSet:
    ints = draw(st.sets(st.sampled_from(INT_NAMES)))
    floats = draw(st.sets(st.sampled_from(FLOAT_NAMES)))
    data: dict[str, int | float] = {n: draw(int_values) for n in ints}
    data.update({n: draw(float_values) for n in floats})
    return ParamSet(data, {n: SCHEMA[n].type_code for n in data})


@st.composite
def param_sets_with_unknown_names(draw: st.DrawFn) -> ParamSet:
    base = draw(board_param_sets())
    names = draw(st.sets(st.text(min_size=1, max_size=20).filter(lambda s: s not in SCHEMA)))
    data = dict(base.data)
    codes = dict(base.type_codes)
    for name in names:
        code = draw(st.sampled_from([6, 9]))
        data[name] = draw(int_values if code == 6 else float_values)
        codes[name] = code
    return ParamSet(data, codes)


@settings(max_examples=200, database=None, deadline=None)
@given(board_param_sets())
def test_property_round_trip_board_params(p: ParamSet) -> None:
    text = dumps_params(p)
    back = loads_params(text)
    _assert_bit_identical(back, _unsigned_zeros(p))
    assert dumps_params(back) == text
    if len(p):
        names = [m[1] for m in LINE_RE.finditer(text)]
        assert names == sorted(p)
        assert len(text.splitlines()) == len(p)


@settings(max_examples=200, database=None, deadline=None)
@given(param_sets_with_unknown_names())
def test_property_round_trip_with_unknown_names(p: ParamSet) -> None:
    back = loads_params(dumps_params(p))
    _assert_bit_identical(back, _unsigned_zeros(p))
    assert sorted(back.unknown_names()) == sorted(p.unknown_names())


@settings(max_examples=300, database=None, deadline=None)
@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-3.4e38, max_value=3.4e38))
def test_property_any_double_text_reads_as_its_float32(x: float) -> None:
    p = loads_params(f"- {{name: MOTOR_KV, type: 9, value: {x!r}}}")
    assert _bits(p["MOTOR_KV"]) == _bits(float(np.float32(x)))

"""The eleven canned mixers against the tables and applied matrices printed by the firmware."""

from __future__ import annotations

import re

import numpy as np
import pytest

from flightmix import MixerError, MixerTable, OutputType, canned_mixer
from flightmix.firmware._canned import (
    CANNED_NAMES,
    FIRMWARE_NAMES,
    canned_id,
    stored_table,
)
from flightmix.firmware._tables import INPUT_LABELS

IDS = list(range(11))


def _f32(x: object) -> np.ndarray:
    return np.array(x, dtype=np.float32)


def _differing_bits(got: np.ndarray, want: np.ndarray) -> list[tuple[int, int, float, float]]:
    """Entries (row, col, got, want) whose float32 bits differ."""
    g, w = _f32(got), _f32(want)
    rows, cols = np.nonzero(g.view(np.uint32) != w.view(np.uint32))
    pairs = zip(rows.tolist(), cols.tolist(), strict=True)
    return [(r, c, float(g[r, c]), float(w[r, c])) for r, c in pairs]


@pytest.mark.parametrize("mixer_id", IDS)
def test_stored_table_is_the_firmware_table(canned_data, mixer_id):
    got = stored_table(mixer_id)
    want = _f32(canned_data[mixer_id]["canned"])
    assert got.dtype == np.float32
    assert got.shape == (10, 10)
    assert np.array_equal(got.view(np.uint32), want.view(np.uint32))


@pytest.mark.parametrize("mixer_id", IDS)
def test_primary_matrix_is_what_the_firmware_applies(canned_data, mixer_id):
    t = canned_mixer(mixer_id)
    want = _f32(canned_data[mixer_id]["primary"])
    assert t.matrix.dtype == np.float32
    assert t.matrix.shape == (10, 10)
    # Every bit: the firmware's own float32 inversion (issue 21), zeros included.
    assert _differing_bits(t.matrix, want) == [], CANNED_NAMES[mixer_id]


@pytest.mark.parametrize("mixer_id", IDS)
def test_secondary_matrix_is_what_the_firmware_applies(canned_data, mixer_id):
    t = canned_mixer(mixer_id, as_secondary=True)
    want = _f32(canned_data[mixer_id]["secondary"])
    assert _differing_bits(t.matrix, want) == [], f"{CANNED_NAMES[mixer_id]} as secondary"


def test_fixed_wing_secondary_differs_from_primary(canned_data):
    # Quirk 1: a canned secondary 9 or 10 is pseudo-inverted; the V-tail's gains double.
    for i in (9, 10):
        pri = _f32(canned_data[i]["primary"])
        assert np.array_equal(canned_mixer(i).matrix, pri)  # applied as stored
        assert np.array_equal(canned_mixer(i).matrix, stored_table(i))
    vt_pri, vt_sec = canned_mixer(10).matrix, canned_mixer(10, as_secondary=True).matrix
    assert not np.allclose(vt_pri, vt_sec)
    np.testing.assert_allclose(np.abs(vt_sec[4:6, 1:3]), 2 * np.abs(vt_pri[4:6, 1:3]), atol=2e-6)
    for i in range(9):
        assert np.array_equal(canned_mixer(i).matrix, canned_mixer(i, as_secondary=True).matrix)


@pytest.mark.parametrize("mixer_id", IDS)
@pytest.mark.parametrize("as_secondary", [False, True])
def test_header_is_the_firmware_header(canned_data, mixer_id, as_secondary):
    t = canned_mixer(mixer_id, as_secondary=as_secondary)
    d = canned_data[mixer_id]
    assert [o.short for o in t.output_types] == d["output_type"]
    assert all(isinstance(o, OutputType) for o in t.output_types)
    assert list(t.pwm_rate_hz) == [float(x) for x in d["pwm_rate"]]
    assert t.id == mixer_id
    assert t.name == CANNED_NAMES[mixer_id]
    assert d["name"] == FIRMWARE_NAMES[mixer_id]


@pytest.mark.parametrize("mixer_id", IDS)
def test_effectiveness(mixer_id):
    pri = canned_mixer(mixer_id)
    sec = canned_mixer(mixer_id, as_secondary=True)
    if mixer_id in (9, 10):
        assert pri.effectiveness is None
    else:
        assert pri.effectiveness is not None
        assert np.array_equal(pri.effectiveness, stored_table(mixer_id))
    # Every canned secondary is inverted, so it has the table it came from.
    assert sec.effectiveness is not None
    assert np.array_equal(sec.effectiveness, stored_table(mixer_id))


@pytest.mark.parametrize("mixer_id", IDS)
def test_lookups_agree(mixer_id):
    want = canned_mixer(mixer_id)
    keys = [
        mixer_id,
        np.int64(mixer_id),
        str(mixer_id),
        f" {mixer_id} ",
        CANNED_NAMES[mixer_id],
        CANNED_NAMES[mixer_id].upper(),
        FIRMWARE_NAMES[mixer_id],
        FIRMWARE_NAMES[mixer_id].lower(),
    ]
    for key in keys:
        assert canned_id(key) == mixer_id, key
        got = canned_mixer(key)
        assert got.id == mixer_id, key
        assert np.array_equal(got.matrix, want.matrix), key
        assert got.output_types == want.output_types, key
        sec = canned_mixer(key, as_secondary=True)
        assert np.array_equal(sec.matrix, canned_mixer(mixer_id, as_secondary=True).matrix)


@pytest.mark.parametrize(
    "bad",
    ["quad_y", "QUADCOPTER", "", "custom", 11, -1, "11", "-1", 12, 255, True, False, None, 2.0],
)
def test_unknown_mixer_raises(bad):
    with pytest.raises(MixerError):
        canned_mixer(bad)
    with pytest.raises(MixerError):
        canned_mixer(bad, as_secondary=True)


def test_mixer_error_message_names_the_input():
    with pytest.raises(MixerError, match="quad_y"):
        canned_mixer("quad_y")
    with pytest.raises(MixerError, match="11"):
        canned_mixer(11)


@pytest.mark.parametrize("mixer_id", IDS)
def test_matrix_is_read_only(mixer_id):
    t = canned_mixer(mixer_id)
    before = t.matrix.copy()
    assert not t.matrix.flags.writeable
    with pytest.raises(ValueError):
        t.matrix[2, 0] = 5.0
    if t.effectiveness is not None:
        with pytest.raises(ValueError):
            t.effectiveness[2, 0] = 5.0
    # The cached table is unchanged for the next caller.
    assert np.array_equal(canned_mixer(mixer_id).matrix, before)


def test_mixer_table_copies_and_validates():
    src = np.eye(10, dtype=np.float64)
    types = (OutputType.MOTOR,) * 4 + (OutputType.AUX,) * 6
    t = MixerTable("custom", 11, types, (490.0,) * 10, src)
    src[0, 0] = 7.0
    assert t.matrix[0, 0] == 1.0
    assert t.matrix.dtype == np.float32
    with pytest.raises(ValueError):
        MixerTable("custom", 11, types, (490.0,) * 10, np.eye(9))
    with pytest.raises(ValueError):
        MixerTable("custom", 11, types[:9], (490.0,) * 10, np.eye(10))


@pytest.mark.parametrize("mixer_id", IDS)
def test_repr_shows_labelled_matrix(mixer_id):
    t = canned_mixer(mixer_id)
    lines = repr(t).splitlines()
    assert CANNED_NAMES[mixer_id] in lines[0]
    assert f"id {mixer_id}" in lines[0]
    header = lines[1].split()
    assert header == [f"out{i}:{o.label}" for i, o in enumerate(t.output_types)]
    rows = lines[2:]
    assert len(rows) == 10
    for label, line, want in zip(INPUT_LABELS, rows, t.matrix, strict=True):
        cells = line.split()
        assert cells[0] == label
        values = np.array([float(c) for c in cells[1:]])
        assert values.shape == (10,)
        np.testing.assert_allclose(values, want, rtol=1e-5, atol=0)
    assert [r.split()[0] for r in rows] == [
        "Fx",
        "Fy",
        "Fz",
        "Qx",
        "Qy",
        "Qz",
        "u6",
        "u7",
        "u8",
        "u9",
    ]
    assert re.search(r"out0:(motor|servo)", lines[1])

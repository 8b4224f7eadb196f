"""Replaying command logs in chunks: every format, chunk boundaries, bad rows, interruptions."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from flightmix import Mixer
from flightmix.cli import main
from flightmix.errors import CommandFileError, MixerError, OutputExistsError
from flightmix.logs._commands import OUTPUT_COLUMNS, read_commands
from flightmix.logs._csvformat import RowFormatter, python_row
from flightmix.logs._readers import open_commands
from flightmix.logs._replay import replay
from flightmix.logs._writers import NPY_DTYPE, ParquetWriter

FORMATS = ("csv", "parquet", "arrow", "npy")
N_ROWS = 3000


def _mixer() -> Mixer:
    # Custom-free canned quad X as primary, hex X as secondary: override matters per row.
    return Mixer({"PRIMARY_MIXER": 2, "SECONDARY_MIXER": 4, "MOTOR_IDLE_THR": 0.05})


def _columns(n: int, seed: int = 3) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    cols: dict[str, np.ndarray] = {
        name: rng.uniform(-0.8, 0.8, n).astype(np.float32)
        for name in ("Fx", "Fy", "Fz", "Qx", "Qy", "Qz", "u6")
    }
    cols["Fz"] = rng.uniform(-1.0, 0.0, n).astype(np.float32)
    cols["override"] = rng.integers(0, 1024, n).astype(np.int32)
    cols["armed"] = rng.random(n) < 0.9
    return cols


def _write_log(path: Path, cols: dict[str, np.ndarray]) -> None:
    kind = path.suffix[1:]
    if kind == "csv":
        with path.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(list(cols))
            rows = zip(*(c.tolist() for c in cols.values()), strict=True)
            for row in rows:
                w.writerow([f"{x:.9g}" if isinstance(x, float) else int(x) for x in row])
    elif kind == "npy":
        dtype = [(k, v.dtype.str) for k, v in cols.items()]
        a = np.empty(len(cols["Fx"]), dtype=dtype)
        for k, v in cols.items():
            a[k] = v
        np.save(path, a)
    else:
        table = pa.table(cols)
        if kind == "parquet":
            pq.write_table(table, path, row_group_size=1000)
        else:
            with pa.ipc.new_file(path, table.schema) as w:
                for batch in table.to_batches(max_chunksize=700):
                    w.write_batch(batch)


def _read_outputs(path: Path) -> tuple[np.ndarray, np.ndarray]:
    kind = path.suffix[1:]
    if kind == "csv":
        rows = path.read_text().splitlines()
        assert rows[0].split(",") == list(OUTPUT_COLUMNS)
        values = np.array([[float(x) for x in r.split(",")] for r in rows[1:]])
        return values[:, :14].astype(np.float32), values[:, 14:].astype(np.int32)
    if kind == "npy":
        a = np.load(path)
        assert a.dtype == NPY_DTYPE
        raw = np.stack([a[f"raw_{i}"] for i in range(14)], axis=1)
        return raw, np.stack([a[f"pwm_us_{i}"] for i in range(14)], axis=1)
    table = pq.read_table(path) if kind == "parquet" else pa.ipc.open_file(path).read_all()
    assert table.schema.names == list(OUTPUT_COLUMNS)
    raw = np.stack([table.column(f"raw_{i}").to_numpy() for i in range(14)], axis=1)
    return raw, np.stack([table.column(f"pwm_us_{i}").to_numpy() for i in range(14)], axis=1)


@pytest.fixture(scope="module")
def expected() -> tuple[np.ndarray, np.ndarray]:
    """Outputs of the per-row API, one ``mix()`` per command."""
    cols = _columns(N_ROWS)
    mixer = _mixer()
    raw = np.empty((N_ROWS, 14), dtype=np.float32)
    pwm = np.empty((N_ROWS, 14), dtype=np.int32)
    for n in range(N_ROWS):
        u = [float(cols[c][n]) for c in ("Fx", "Fy", "Fz", "Qx", "Qy", "Qz", "u6")]
        out = mixer.mix(
            u + [0.0] * 3, override=int(cols["override"][n]), armed=bool(cols["armed"][n])
        )
        raw[n], pwm[n] = out.raw, out.pwm_us
    return raw, pwm


@pytest.mark.parametrize("src_kind", FORMATS)
@pytest.mark.parametrize("dst_kind", FORMATS)
def test_round_trip_in_every_format_equals_the_per_row_api(
    tmp_path: Path, src_kind: str, dst_kind: str, expected: tuple[np.ndarray, np.ndarray]
) -> None:
    src = tmp_path / f"in.{src_kind}"
    dst = tmp_path / f"out.{dst_kind}"
    _write_log(src, _columns(N_ROWS))
    result = replay(_mixer(), src, dst, chunk_rows=1024, block_bytes=50_000)
    assert result.rows == N_ROWS
    raw, pwm = _read_outputs(dst)
    assert np.array_equal(raw.view(np.uint32), expected[0].view(np.uint32))
    assert np.array_equal(pwm, expected[1])


def test_csv_output_is_byte_identical_to_percent_formatting(tmp_path: Path) -> None:
    src = tmp_path / "in.csv"
    _write_log(src, _columns(N_ROWS))
    out = tmp_path / "out.csv"
    replay(_mixer(), src, out)
    batch = _mixer().mix_batch(read_commands(src).commands,
                               override=read_commands(src).override,
                               armed=read_commands(src).armed)  # fmt: skip
    header = (",".join(OUTPUT_COLUMNS) + "\n").encode()
    rows = b"".join(python_row(batch.raw[i], batch.pwm_us[i]) for i in range(N_ROWS))
    assert out.read_bytes() == header + rows


def test_formatter_matches_python_on_awkward_values() -> None:
    rng = np.random.default_rng(11)
    bits = rng.integers(0, 2**32, (4000, 14), dtype=np.uint64).astype(np.uint32)
    raw = bits.view(np.float32).copy()
    raw[:1000] = rng.uniform(0, 1, (1000, 14)).astype(np.float32)
    raw[1000:1100, 0] = np.float32(2.0**-14)  # a tie at the 10th digit: rounds to even
    raw[1100:1200, 1] = -0.0
    raw[1200:1300, 2] = np.nan
    raw[1300, 3], raw[1301, 3] = np.inf, -np.inf
    raw[1400:1500] = rng.integers(0, 1 << 24, (100, 14)) / 2.0 ** rng.integers(0, 40, (100, 14))
    raw[1500:1600, :4] = [0.9999999999, 999999999.0, 0.00099999999, 1.2345e-3]
    # Ties at the 10th significant digit (1 + 1/512 = 1.001953125): round half to even.
    raw[1600:1700, :3] = [1.001953125, 1.005859375, 300.001953125]
    pwm = rng.integers(-(2**31), 2**31, (4000, 14)).astype(np.int32)
    text = b"".join(bytes(p) for p in RowFormatter().format(raw, pwm))
    assert text == b"".join(python_row(raw[i], pwm[i]) for i in range(4000))


@pytest.mark.parametrize("engine", ["pyarrow", "numpy"])
def test_results_do_not_depend_on_chunk_size_or_engine(tmp_path: Path, engine: str) -> None:
    src = tmp_path / "in.csv"
    cols = _columns(N_ROWS)
    _write_log(src, cols)
    # A blank line and CRLF line endings in the middle of the file.
    text = src.read_text().splitlines()
    text.insert(1500, "")
    src.write_bytes(("\r\n".join(text) + "\r\n").encode())
    reference = tmp_path / "ref.csv"
    replay(_mixer(), src, reference, engine="pyarrow")
    for block in (1024, 4099, 1 << 20):
        out = tmp_path / f"out{block}.csv"
        replay(_mixer(), src, out, engine=engine, block_bytes=block)
        assert out.read_bytes() == reference.read_bytes(), block
    npy = tmp_path / "in.npy"
    _write_log(npy, cols)
    for chunk in (1, 7, 2048, 10**6):
        out = tmp_path / f"out{chunk}.npy"
        replay(_mixer(), npy, out, chunk_rows=chunk)
        assert np.array_equal(_read_outputs(out)[0], _read_outputs(reference)[0])
    # Columnar outputs (Fortran-ordered buffers, one set per chunk size): 3,000 rows read 700
    # or 1,500 at a time, the last chunk of 700 shorter.
    pq_in = tmp_path / "in.parquet"
    _write_log(pq_in, cols)
    for chunk in (700, 1500):
        for kind in ("parquet", "arrow"):
            out = tmp_path / f"out{chunk}.{kind}"
            replay(_mixer(), pq_in, out, chunk_rows=chunk)
            raw, pwm = _read_outputs(out)
            ref_raw, ref_pwm = _read_outputs(reference)
            assert np.array_equal(raw.view(np.uint32), ref_raw.view(np.uint32)), (chunk, kind)
            assert np.array_equal(pwm, ref_pwm), (chunk, kind)


def _big_csv(path: Path, rows: int, bad_line: int, bad: str) -> None:
    lines = ["Fx,Fy,Fz,Qx,Qy,Qz"] + ["0.01,0,-0.5,0.125,0,0.25"] * (rows)
    lines[bad_line - 1] = bad
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("engine", ["pyarrow", "numpy"])
@pytest.mark.parametrize(
    ("bad", "message"),
    [
        ("0,0,-0.5,abc,0,0", ":123457: Qx: expected a number, got 'abc'"),
        ("0,0,nan,0,0,0", ":123457: Fz: expected a finite number"),
        ("0,0,-0.5,0,0", ":123457: expected 6 values"),
        ("0,0,1e39,0,0,0", ":123457: Fz: 1e39 does not fit in float32"),
    ],
)
def test_malformed_row_in_a_large_file_is_one_line_and_leaves_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], engine: str, bad: str, message: str
) -> None:
    src = tmp_path / "big.csv"
    _big_csv(src, 200_000, 123_457, bad)
    out = tmp_path / "out.csv"
    with pytest.raises(CommandFileError) as info:
        replay(_mixer(), src, out, engine=engine, block_bytes=1 << 16)
    assert str(info.value) == f"{src}{message}" or message in str(info.value)
    assert "\n" not in str(info.value)
    assert os.listdir(tmp_path) == ["big.csv"]
    if engine == "pyarrow":
        code = main(["mix", "--mixer", "quad_x", "--input", str(src), "--output", str(out)])
        err = capsys.readouterr().err
        assert code == 2 and err.count("\n") == 1 and message in err
        assert err.startswith("flightmix: error: ")
        assert os.listdir(tmp_path) == ["big.csv"]


@pytest.mark.parametrize("kind", ["parquet", "arrow", "npy"])
def test_bad_rows_in_binary_logs_name_row_and_column(tmp_path: Path, kind: str) -> None:
    cols = _columns(N_ROWS)
    cols["Qy"][2345] = np.nan
    src = tmp_path / f"in.{kind}"
    _write_log(src, cols)
    with pytest.raises(CommandFileError, match=r"in\.\w+: row 2346: Qy: expected a finite number"):
        replay(_mixer(), src, tmp_path / "out.csv", chunk_rows=1000)
    assert sorted(os.listdir(tmp_path)) == [src.name]
    cols = _columns(10)
    cols["override"][4] = 4096
    _write_log(src, cols)
    with pytest.raises(CommandFileError, match=r"row 5: override: expected an integer 0\.\.1023"):
        replay(_mixer(), src, tmp_path / "out.csv")
    del cols["Qz"]
    _write_log(src, cols)
    with pytest.raises(CommandFileError, match="missing column"):
        replay(_mixer(), src, tmp_path / "out.csv")


def test_interrupted_replay_leaves_no_output(tmp_path: Path) -> None:
    src = tmp_path / "in.csv"
    _write_log(src, _columns(N_ROWS))
    out = tmp_path / "out.parquet"

    def interrupt(done: int, fraction: float | None) -> None:
        if done > 1000:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        replay(_mixer(), src, out, block_bytes=20_000, progress=interrupt)
    assert os.listdir(tmp_path) == ["in.csv"]


@pytest.mark.parametrize("write_behind", [True, False], ids=["write-behind", "inline"])
def test_a_failed_write_stops_the_replay_and_leaves_no_output(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, write_behind: bool
) -> None:
    """A chunk is written on another thread while the next is mixed: an error there (a full
    disk) is raised in the caller, in order, and the output is thrown away."""
    src = tmp_path / "in.npy"
    _write_log(src, _columns(N_ROWS))
    written: list[int] = []
    real_write = ParquetWriter.write

    def failing_write(self: ParquetWriter, raw: np.ndarray, pwm: np.ndarray) -> None:
        if len(written) == 3:
            raise OSError(28, "No space left on device")
        written.append(raw.shape[0])
        real_write(self, raw, pwm)

    monkeypatch.setattr(ParquetWriter, "write", failing_write)
    with pytest.raises(OSError, match="No space left"):
        replay(_mixer(), src, tmp_path / "out.parquet", chunk_rows=500, write_behind=write_behind)
    assert written == [500, 500, 500]
    assert os.listdir(tmp_path) == ["in.npy"]


def test_write_behind_gives_the_same_file(tmp_path: Path) -> None:
    src = tmp_path / "in.npy"
    _write_log(src, _columns(N_ROWS))
    for kind in ("csv", "parquet"):
        a, b = tmp_path / f"a.{kind}", tmp_path / f"b.{kind}"
        replay(_mixer(), src, a, chunk_rows=333, write_behind=True)
        replay(_mixer(), src, b, chunk_rows=333, write_behind=False)
        if kind == "csv":
            assert a.read_bytes() == b.read_bytes()
        else:
            assert pq.read_table(a).equals(pq.read_table(b))


def _writing_into(pid: int, folder: Path) -> bool:
    """Whether process ``pid`` has a file open in ``folder``: a named temporary file, or (on
    Linux) the nameless O_TMPFILE one, which /proc shows as ``folder/#N (deleted)``."""
    if any(p.endswith(".tmp") for p in os.listdir(folder)):
        return True
    try:
        links = [os.readlink(f"/proc/{pid}/fd/{fd}") for fd in os.listdir(f"/proc/{pid}/fd")]
    except OSError:
        return False
    return any(link.startswith(f"{folder}/#") or link.startswith(f"{folder}/.") for link in links)


def test_ctrl_c_on_the_command_line_leaves_no_output(tmp_path: Path) -> None:
    out = tmp_path / "out.csv"
    proc = subprocess.Popen(
        [sys.executable, "-m", "flightmix", "mix", "--mixer", "quad_x", "--input", "-",
         "--output", str(out)],
        stdin=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path,
    )  # fmt: skip
    assert proc.stdin is not None
    proc.stdin.write(b"Fx,Fy,Fz,Qx,Qy,Qz\n" + b"0,0,-0.5,0.1,0,0\n" * 300_000)
    proc.stdin.flush()
    deadline = time.monotonic() + 60
    while not _writing_into(proc.pid, tmp_path):  # writing has begun
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert b"interrupted" in err and b"Traceback" not in err
    assert os.listdir(tmp_path) == []


def test_refuses_to_overwrite_before_reading(tmp_path: Path) -> None:
    src = tmp_path / "in.csv"
    _write_log(src, _columns(10))
    out = tmp_path / "out.arrow"
    out.write_bytes(b"precious")
    with pytest.raises(OutputExistsError):
        replay(_mixer(), src, out)
    assert out.read_bytes() == b"precious"
    replay(_mixer(), src, out, force=True)
    assert _read_outputs(out)[0].shape == (10, 14)


def test_csv_from_stdin_to_stdout(tmp_path: Path) -> None:
    src = tmp_path / "in.csv"
    _write_log(src, _columns(500))
    ref = tmp_path / "ref.csv"
    replay(_mixer(), src, ref)
    cmd = [sys.executable, "-m", "flightmix", "mix", "--params", str(tmp_path / "p.yaml"),
           "--input", "-", "--output", "-"]  # fmt: skip
    from flightmix import save_params

    save_params(_mixer().params, tmp_path / "p.yaml")
    res = subprocess.run(cmd, input=src.read_bytes(), capture_output=True, check=False)
    assert res.returncode == 0, res.stderr
    assert res.stdout == ref.read_bytes()


def test_warnings_are_counted_over_the_whole_log(tmp_path: Path) -> None:
    mixer = _mixer()
    cmds = np.zeros((5000, 6), dtype=np.float32)
    cmds[:, 2] = -0.5
    cmds[::3, 3] = 10.0  # a roll that saturates: output above 2 on a third of the rows
    np.save(tmp_path / "in.npy", cmds)
    result = replay(mixer, tmp_path / "in.npy", tmp_path / "out.npy", chunk_rows=512)
    assert result.warnings == mixer.mix_batch(cmds).warnings
    assert "in 1667 of 5000 commands" in result.warnings[-1]


def test_mix_batch_writes_into_the_callers_arrays() -> None:
    mixer = _mixer()
    cmds = np.random.default_rng(5).uniform(-1, 1, (5000, 10)).astype(np.float32)
    fresh = mixer.mix_batch(cmds)
    raw = np.full((5000, 14), -1, dtype=np.float32)
    pwm = np.zeros((5000, 14), dtype=np.int32)
    peak = np.zeros(5000, dtype=np.float32)
    again = mixer.mix_batch(cmds, out=(raw, pwm, peak))
    assert again.raw is raw and again.pwm_us is pwm and again.max_output is peak
    assert np.array_equal(raw, fresh.raw) and np.array_equal(pwm, fresh.pwm_us)
    reused = mixer.mix_batch(cmds[::-1].copy(), out=again)
    assert np.array_equal(reused.raw, fresh.raw[::-1])
    with pytest.raises(MixerError, match="out: raw"):
        mixer.mix_batch(cmds, out=(raw[:10], pwm, peak))
    with pytest.raises(MixerError, match="expected a writable contiguous array"):
        mixer.mix_batch(cmds[:2500], out=(raw[::2], pwm[::2], peak[::2]))
    with pytest.raises(MixerError, match="the same memory order"):
        mixer.mix_batch(cmds, out=(np.asfortranarray(raw), pwm, peak))


@pytest.mark.parametrize("n", [1, 700, 5000], ids=["one", "serial", "parallel"])
def test_mix_batch_into_fortran_ordered_arrays_gives_the_same_bits(n: int) -> None:
    """Fortran-ordered out arrays (one contiguous column per output, for columnar writers)
    hold exactly what C-ordered ones do, and the caller's arrays are the result's."""
    mixer = _mixer()
    rng = np.random.default_rng(n)
    cmds = rng.uniform(-1.5, 1.5, (n, 10))
    armed = rng.random(n) < 0.8
    fresh = mixer.mix_batch(cmds, armed=armed)
    raw = np.full((n, 14), np.nan, dtype=np.float32, order="F")
    pwm = np.zeros((n, 14), dtype=np.int32, order="F")
    peak = np.zeros(n, dtype=np.float32)
    got = mixer.mix_batch(cmds, armed=armed, out=(raw, pwm, peak))
    assert got.raw is raw and got.pwm_us is pwm
    assert np.array_equal(raw.view(np.int32), fresh.raw.view(np.int32))
    assert np.array_equal(pwm, fresh.pwm_us)
    assert np.array_equal(peak, fresh.max_output)


def test_mix_chunks_equals_one_batch(tmp_path: Path) -> None:
    mixer = _mixer()
    cmds = np.random.default_rng(6).uniform(-1, 1, (10_000, 6))
    path = tmp_path / "c.npy"
    np.save(path, cmds)
    mapped = np.load(path, mmap_mode="r")
    override = np.arange(10_000) % 4
    whole = mixer.mix_batch(cmds, override=override)
    seen = 0
    for start, part in mixer.mix_chunks(mapped, chunk_rows=3000, override=override):
        n = part.raw.shape[0]
        assert start == seen
        assert np.array_equal(part.raw, whole.raw[start : start + n])
        seen += n
    assert seen == 10_000


def test_warmup_command_prints_each_variant(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    # flightmix warmup takes warm_up from the package (which may have cached it already)
    monkeypatch.setattr(
        "flightmix.logs.warm_up", lambda: [("mix (one command)", 0.5), ("CSV formatter", 1.0)]
    )
    monkeypatch.setattr("flightmix.cli._warmup.warm_up_rest", lambda: [])
    assert main(["warmup"]) == 0
    out = capsys.readouterr().out
    assert "mix (one command)" in out and "total" in out and "1.500" in out


def test_open_commands_reports_progress_fraction(tmp_path: Path) -> None:
    src = tmp_path / "in.csv"
    _write_log(src, _columns(N_ROWS))
    with open_commands(src, block_bytes=10_000) as r:
        fractions = [r.fraction_done() for _ in r]
    assert fractions[-1] == 1.0 and all(a is not None for a in fractions)
    assert fractions == sorted(fractions)  # type: ignore[type-var]


@pytest.mark.parametrize("n", [700, 5000], ids=["serial-size", "parallel-size"])
def test_mix_batch_on_one_thread_or_all_gives_the_same_bits(n: int) -> None:
    mixer = _mixer()
    cmds = np.random.default_rng(n).uniform(-1.2, 1.2, (n, 10))
    auto = mixer.mix_batch(cmds)
    for parallel in (False, True):
        got = mixer.mix_batch(cmds, parallel=parallel)
        assert np.array_equal(got.raw.view(np.int32), auto.raw.view(np.int32)), parallel
        assert np.array_equal(got.pwm_us, auto.pwm_us), parallel


def test_parquet_output_compresses_only_the_constant_columns(tmp_path: Path) -> None:
    """The codecs come from the first chunk: unused outputs (constant) are snappy, the mixed
    ones are stored plain; every value still reads back exactly."""
    src = tmp_path / "in.parquet"
    cols = _columns(N_ROWS)
    _write_log(src, cols)
    out = tmp_path / "out.parquet"
    replay(_mixer(), src, out, chunk_rows=1024)
    meta = pq.ParquetFile(out).metadata
    raw, pwm = _read_outputs(out)
    first = {**{f"raw_{i}": raw[:1024, i] for i in range(14)},
             **{f"pwm_us_{i}": pwm[:1024, i] for i in range(14)}}  # fmt: skip
    codecs = {meta.schema.column(j).name: meta.row_group(0).column(j).compression
              for j in range(meta.num_columns)}  # fmt: skip
    constant = {name for name, v in first.items() if (v == v[0]).all()}
    assert constant and constant != set(codecs)  # both kinds are present in this log
    for name, codec in codecs.items():
        assert codec == ("SNAPPY" if name in constant else "UNCOMPRESSED"), name
    # Later row groups keep the codecs of the first.
    assert {meta.row_group(2).column(j).compression for j in range(28)} == {
        "SNAPPY",
        "UNCOMPRESSED",
    }


def test_an_empty_log_gives_a_valid_empty_parquet_file(tmp_path: Path) -> None:
    src = tmp_path / "in.csv"
    src.write_text("Fx,Fy,Fz,Qx,Qy,Qz\n")
    out = tmp_path / "out.parquet"
    assert replay(_mixer(), src, out).rows == 0
    table = pq.read_table(out)
    assert table.num_rows == 0 and table.schema.names == list(OUTPUT_COLUMNS)


def test_parquet_and_arrow_logs_are_cut_into_full_chunks(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, expected: tuple[np.ndarray, np.ndarray]
) -> None:
    """Whatever the sizes of a file's row groups or record batches, chunks are full (the last
    one shorter) and the rows are the same. A Parquet row group up to WHOLE_GROUP_ROWS is
    read whole; a larger one in batches (bounded memory)."""
    import flightmix.logs._binary_readers as binary_readers

    table = pa.table(_columns(N_ROWS))
    batched: list[int] = []
    real_iter_batches = pq.ParquetFile.iter_batches

    def spy(self: pq.ParquetFile, *args: object, **kwargs: object) -> object:
        batched.append(1)
        return real_iter_batches(self, *args, **kwargs)

    monkeypatch.setattr(pq.ParquetFile, "iter_batches", spy)
    mixed = (250, 1200, 50, 500, 1000)
    for sizes, limit, in_batches in [
        ((1000,) * 3, 1000, False),
        ((1000,) * 3, 999, True),
        ((70,) * 42 + (60,), 1000, False),
        (mixed, 1000, True),
    ]:
        batched.clear()
        monkeypatch.setattr(binary_readers, "WHOLE_GROUP_ROWS", limit)
        for kind in ("parquet", "arrow"):
            src = tmp_path / f"in{len(sizes)}_{limit}.{kind}"
            if kind == "parquet":
                writer: Any = pq.ParquetWriter(src, table.schema)
            else:
                writer = pa.ipc.new_file(src, table.schema)
            with writer:
                start = 0
                for size in sizes:
                    writer.write_table(table.slice(start, size))
                    start += size
            with open_commands(src, chunk_rows=300) as r:
                assert [log.commands.shape[0] for log in r] == [300] * 10, (kind, sizes, limit)
            out = tmp_path / f"out{len(sizes)}_{limit}_{kind}.npy"
            replay(_mixer(), src, out, chunk_rows=300)
            raw, pwm = _read_outputs(out)
            assert np.array_equal(raw.view(np.uint32), expected[0].view(np.uint32))
            assert np.array_equal(pwm, expected[1])
        assert bool(batched) == in_batches, (sizes, limit)


@pytest.mark.parametrize(
    ("dst_kind", "write_behind", "parallel"),
    [("parquet", True, False), ("npy", True, False), ("csv", True, None), ("parquet", False, None)],
)
def test_replay_mixes_on_one_thread_only_beside_a_single_threaded_writer(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    dst_kind: str,
    write_behind: bool,
    parallel: bool | None,
) -> None:
    src = tmp_path / "in.npy"
    _write_log(src, _columns(N_ROWS))
    seen: list[object] = []
    real = Mixer.mix_batch

    def spy(self: Mixer, *args: Any, **kwargs: Any) -> Any:
        seen.append(kwargs.get("parallel", "absent"))
        return real(self, *args, **kwargs)

    monkeypatch.setattr(Mixer, "mix_batch", spy)
    replay(_mixer(), src, tmp_path / f"out.{dst_kind}", chunk_rows=1000, write_behind=write_behind)
    assert seen == [parallel] * 3

"""Open-loop replay of the board's outputs (``flightmix sim --airframe AF --outputs-log LOG``):
against closed-form answers, against rosflight_sim's own numbers, and its malformed logs.

rosflight_sim's trajectories (``tests/data/rosflight_sim_trajectories.json``, two open-loop
flights of its shipped vehicle computed by its own physics at 4 kHz) are replayed on the
vehicle ``flightmix convert --from rosflight-sim`` makes of its shipped parameter file; no
number of either file is typed here. Measured errors are printed (``pytest -s``).
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from flightmix.cli import main
from flightmix.errors import SimError
from flightmix.formats._flightmix_file import load_airframe
from flightmix.sim import _physics as ph
from flightmix.sim._openloop import STEP_S, OpenLoop, raw_from_pwm, replay_outputs
from flightmix.sim._trace import trace_columns
from flightmix.sim._vehicle import kernel_params, sim_vehicle

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
QUAD = ROOT / "examples" / "airframes" / "quad_x.yaml"
TRAJECTORIES = json.loads((DATA / "rosflight_sim_trajectories.json").read_text())
#: The issue's tolerances: position (m), velocity (m/s), attitude (deg).
TOL_M, TOL_M_S, TOL_DEG = 0.02, 0.02, 0.2
CHECK_TIMES_S = (0.5, 1.0, 2.0)


# -- helpers --------------------------------------------------------------------------------------
def _write_log(path: Path, columns: list[str], rows: list[list[float]] | np.ndarray) -> Path:
    lines = [",".join(columns)] + [",".join(f"{v:.10g}" for v in r) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def _read_trace(path: Path) -> tuple[list[str], np.ndarray]:
    with path.open() as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def _case_log(case: dict, path: Path, swap: tuple[int, int] | None = None) -> Path:
    """The case's log as CSV, ended by a row at the end of its last row's hold (the file's
    rows are each held one log period: the end row marks where the last one stops)."""
    log = np.array(case["log"], dtype=np.float64)
    end = log[-1].copy()
    end[0] += 1.0 / TRAJECTORIES["log_rate_hz"]
    log = np.vstack((log, end))
    columns = ["t_s"] + [f"pwm_us_{k}" for k in range(log.shape[1] - 1)]
    if swap is not None:
        a, b = swap
        columns[1 + a], columns[1 + b] = columns[1 + b], columns[1 + a]
    return _write_log(path, columns, log)


@pytest.fixture(scope="module")
def rosflight_airframe(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """rosflight_sim's shipped vehicle, converted as a user would."""
    out = tmp_path_factory.mktemp("rfsim") / "rosflight_sim.yaml"
    code = main([
        "convert", "--from", "rosflight-sim", str(DATA / "rosflight_sim_multirotor_dynamics.yaml"),
        "--to", "flightmix", "-o", str(out),
    ])  # fmt: skip
    assert code == 0 and out.exists()
    return out


def _deviation(trace: np.ndarray, truth: list[dict], t_s: float) -> tuple[float, float, float]:
    """Largest position (m) and velocity (m/s) component error and the attitude error (deg)
    of the trace row at ``t_s`` against rosflight_sim's state at the same time."""
    k = int(np.argmin(np.abs(trace[:, 0] - t_s)))
    assert abs(trace[k, 0] - t_s) < 1e-9
    ref = min(truth, key=lambda r: abs(r["t_s"] - t_s))
    assert abs(ref["t_s"] - t_s) < 1e-9
    dp = float(np.abs(trace[k, 1:4] - np.array(ref["position_m"])).max())
    dv = float(np.abs(trace[k, 4:7] - np.array(ref["velocity_m_s"])).max())
    dot = abs(float(np.dot(trace[k, 7:11], np.array(ref["quaternion"]))))
    dq = math.degrees(2.0 * math.acos(min(1.0, dot)))
    return dp, dv, dq


def _replay_case(tmp_path: Path, airframe: Path, case: dict, **kw: object) -> np.ndarray:
    log = _case_log(case, tmp_path / "log.csv", **kw)  # type: ignore[arg-type]
    trace = tmp_path / "trace.csv"
    code = main([
        "sim", "--airframe", str(airframe), "--outputs-log", str(log),
        "--start-altitude", str(case["start_altitude_m"]), "-o", str(trace), "--force",
    ])  # fmt: skip
    assert code == 0
    return _read_trace(trace)[1]


# -- against rosflight_sim's own numbers -------------------------------------------------------
def _ground_time(truth: list[dict]) -> float | None:
    """When rosflight_sim's vehicle first reaches the ground (its state at or below z = 0)."""
    return next((r["t_s"] for r in truth if r["position_m"][2] >= 0.0), None)


@pytest.mark.parametrize("case", TRAJECTORIES["cases"], ids=lambda c: c["name"])
def test_replay_follows_rosflight_sim(case: dict, rosflight_airframe: Path, tmp_path: Path) -> None:
    """Within 0.02 m, 0.02 m/s and 0.2 deg at 0.5 s, 1 s, 2 s and the end of the flight.

    The end is the end of the log, or, for a case that ends on the ground, the last log time
    before the touchdown: both must touch down in the same log interval, after which the
    two ground contacts differ by design (rosflight_sim clamps the height and keeps the
    velocity, 12 m/s down through the ground; flightmix's stops the vehicle, as its
    closed-loop simulator does)."""
    trace = _replay_case(tmp_path, rosflight_airframe, case)
    assert trace.shape[0] == len(case["log"]) + 1
    end = float(case["truth"][-1]["t_s"])
    assert trace[-1, 0] == pytest.approx(end, abs=1e-9)
    ground = _ground_time(case["truth"])
    if ground is not None:
        landed = trace[trace[:, 3] >= 0.0, 0]
        assert landed.size and landed[0] == pytest.approx(ground, abs=1e-9), (landed, ground)
        after = trace[:, 0] >= ground
        assert np.all(trace[after, 4:7] == 0.0)  # at rest on the ground
        end = float(trace[int(np.argmax(after)) - 1, 0])
        print(f"{case['name']}: both on the ground by t = {ground:.4f} s; compared to {end} s")
    worst = [0.0, 0.0, 0.0]
    for t in (*CHECK_TIMES_S, end):
        dp, dv, dq = _deviation(trace, case["truth"], t)
        print(f"{case['name']}: t = {t:.4f} s: |dp| {dp:.4f} m, |dv| {dv:.4f} m/s, {dq:.4f} deg")
        worst = [max(worst[0], dp), max(worst[1], dv), max(worst[2], dq)]
    assert worst[0] <= TOL_M and worst[1] <= TOL_M_S and worst[2] <= TOL_DEG, worst


def test_replay_comparison_sees_swapped_outputs(rosflight_airframe: Path, tmp_path: Path) -> None:
    """The comparison above has teeth: the pitch case with the log's outputs 0 and 1 swapped
    (a wiring slip that makes a pitch command a roll-and-yaw one) misses rosflight_sim's state
    far beyond the tolerances."""
    case = next(c for c in TRAJECTORIES["cases"] if "pitch" in c["name"])
    trace = _replay_case(tmp_path, rosflight_airframe, case, swap=(0, 1))
    dp, dv, dq = _deviation(trace, case["truth"], 1.0)
    print(f"outputs 0 and 1 swapped, at 1 s: {dp:.3f} m, {dv:.3f} m/s, {dq:.2f} deg")
    assert dp > 10 * TOL_M and dv > 10 * TOL_M_S and dq > 10 * TOL_DEG


# -- closed-form answers -----------------------------------------------------------------------
@pytest.fixture(scope="module")
def quad_vehicle() -> object:
    return sim_vehicle(load_airframe(QUAD))


def _uneven_times(n: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.concatenate(([0.0], np.cumsum(rng.uniform(0.3e-3, 7e-3, n - 1))))


def test_free_fall_lands_exactly_on_uneven_log_times() -> None:
    """Motors off, no drag: z = z0 + g t^2 / 2 at every log time of a log whose intervals
    range from 0.3 to 7 ms; no RK4 step longer than the stated 1 ms."""
    af = dataclasses.replace(load_airframe(QUAD), body_drag_area_m2=0.0)
    veh = sim_vehicle(af)
    g = float(kernel_params(veh)[ph.P_G])
    t = _uneven_times(300)
    trace, s = replay_outputs(veh, [(t, np.zeros((t.size, 14)))], start_altitude_m=50.0)
    assert np.array_equal(trace[:, 0], t)
    err = float(np.abs(trace[:, 3] - (-50.0 + 0.5 * g * t**2)).max())
    verr = float(np.abs(trace[:, 6] - g * t).max())
    print(f"free fall, {t.size} uneven rows: |z err| {err:.1e} m, |vz err| {verr:.1e} m/s, "
          f"{s.steps} steps, longest {s.longest_step_s * 1e3:.3f} ms")  # fmt: skip
    assert err < 1e-9 and verr < 1e-9
    assert s.longest_step_s <= STEP_S * (1 + 1e-9) and s.max_step_s == STEP_S
    assert s.steps >= math.ceil((t[-1] - t[0]) / STEP_S)
    assert s.rows == t.size and s.n_touchdowns == 0


def test_hold_is_independent_of_the_log_rate(quad_vehicle: object) -> None:
    """The same command sequence logged at 50 Hz and at 400 Hz (each row held to the next)
    flies the same flight: the integration step is the replay's, not the log's."""

    def log(rate: float) -> tuple[np.ndarray, np.ndarray]:
        t = np.arange(0.0, 2.0 + 1e-9, 1.0 / rate)
        raw = np.zeros((t.size, 14))
        raw[:, 0:4] = 0.55
        raw[t >= 0.5, 0] = 0.60  # a step at 0.5 s (a log time of both)
        return t, raw

    def diff(step: float) -> tuple[float, float]:
        kw = {"start_altitude_m": 10.0, "max_step_s": step}
        slow, _ = replay_outputs(quad_vehicle, [log(50.0)], **kw)  # type: ignore[arg-type]
        fast, _ = replay_outputs(quad_vehicle, [log(400.0)], **kw)  # type: ignore[arg-type]
        at = {round(t, 9): k for k, t in enumerate(fast[:, 0])}
        rows = [at[round(t, 9)] for t in slow[:, 0]]
        moved = float(np.abs(slow[-1, 1:4] - slow[0, 1:4]).max())
        return float(np.abs(fast[rows, 1:17] - slow[:, 1:17]).max()), moved

    # 0.5 ms divides both hold intervals: the same RK4 steps, so the same flight to rounding.
    same, moved = diff(0.5e-3)
    # 1 ms: 20 steps of 1 ms against 3 of 0.83 ms per row (the battery sag and motor lag
    # follow the step, first order): close, not equal.
    near, _ = diff(STEP_S)
    print(f"50 Hz vs 400 Hz log: largest state difference {same:.1e} with 0.5 ms steps, "
          f"{near:.1e} with 1 ms steps (it moved {moved:.2f} m)")  # fmt: skip
    assert moved > 1.0 and same < 1e-9 and near < 1e-2


def test_chunks_give_the_same_trace_as_one_piece(quad_vehicle: object) -> None:
    t = _uneven_times(500, seed=3)
    rng = np.random.default_rng(4)
    raw = np.zeros((t.size, 14))
    raw[:, 0:4] = rng.uniform(0.3, 0.8, (t.size, 4))
    whole, s1 = replay_outputs(quad_vehicle, [(t, raw)], start_altitude_m=5.0)  # type: ignore[arg-type]
    cuts = [0, 1, 2, 77, 78, 300, 500]
    pieces = [(t[a:b], raw[a:b]) for a, b in itertools.pairwise(cuts)]
    chunked, s2 = replay_outputs(quad_vehicle, pieces, start_altitude_m=5.0)  # type: ignore[arg-type]
    assert np.array_equal(whole, chunked, equal_nan=True)
    assert s1 == s2


def test_on_the_ground_stays_until_thrust_lifts_it(quad_vehicle: object) -> None:
    t = np.arange(0.0, 1.5, 0.005)
    raw = np.zeros((t.size, 14))
    trace, s = replay_outputs(quad_vehicle, [(t, raw)], start_altitude_m=0.0)  # type: ignore[arg-type]
    assert np.all(trace[:, 1:7] == 0.0) and s.final["landed"] is True and s.n_touchdowns == 0
    raw[t >= 0.5, 0:4] = 1.0  # full throttle from 0.5 s
    trace, s = replay_outputs(quad_vehicle, [(t, raw)], start_altitude_m=0.0)  # type: ignore[arg-type]
    assert np.all(trace[t <= 0.5, 3] == 0.0)
    assert trace[-1, 3] < -0.5 and trace[-1, 6] < 0.0 and s.final["landed"] is False
    print(f"on the ground, full throttle from 0.5 s: {-trace[-1, 3]:.2f} m up at {t[-1]:.3f} s")


def test_touchdown_is_reported_with_its_speed() -> None:
    af = dataclasses.replace(load_airframe(QUAD), body_drag_area_m2=0.0)
    veh = sim_vehicle(af)
    g = float(kernel_params(veh)[ph.P_G])
    t = np.arange(0.0, 1.0, 0.0025)
    trace, s = replay_outputs(veh, [(t, np.zeros((t.size, 14)))], start_altitude_m=2.0)
    t_hit = math.sqrt(2 * 2.0 / g)
    assert s.n_touchdowns == 1 and s.final["landed"] is True
    d = s.touchdowns[0]
    assert t_hit <= d.t_s < t_hit + 0.0025 + 1e-9
    assert abs(d.speed_m_s - g * t_hit) < g * STEP_S
    assert np.all(trace[t >= d.t_s, 4:7] == 0.0) and s.min_altitude_m == 0.0


def test_bad_settings_are_refused(quad_vehicle: object) -> None:
    with pytest.raises(SimError, match="start altitude"):
        OpenLoop(quad_vehicle, -1.0)  # type: ignore[arg-type]
    run = OpenLoop(quad_vehicle, 1.0)  # type: ignore[arg-type]
    run.feed(np.array([0.0, 0.1]), np.zeros((2, 14)))
    with pytest.raises(SimError, match="t_s must increase"):
        run.feed(np.array([0.1]), np.zeros((1, 14)))


def test_raw_from_pwm() -> None:
    assert raw_from_pwm(np.array([1000.0, 1500.0, 2000.0])).tolist() == [0.0, 0.5, 1.0]


# -- the command line ------------------------------------------------------------------------------
def _hover_rows(n: int = 40, pwm: float = 1500.0) -> list[list[float]]:
    return [[0.005 * i, pwm, pwm, pwm, pwm] for i in range(n)]


PWM4 = ["t_s", "pwm_us_0", "pwm_us_1", "pwm_us_2", "pwm_us_3"]


def test_cli_trace_json_and_force(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    log = _write_log(tmp_path / "log.csv", PWM4, _hover_rows())
    out = tmp_path / "trace.csv"
    args = ["sim", "--airframe", str(QUAD), "--outputs-log", str(log), "--start-altitude", "3"]
    assert main([*args, "-o", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["mode"] == "open-loop" and summary["rows"] == 40
    assert summary["integration"]["max_step_s"] == STEP_S
    assert [o["column"] for o in summary["outputs"]] == PWM4[1:]
    header, trace = _read_trace(out)
    assert header == trace_columns(4) and trace.shape == (40, len(header))
    assert np.allclose(trace[:, 0], np.array(_hover_rows())[:, 0], rtol=0, atol=1e-12)
    assert np.isnan(trace[:, 17:27]).all()  # no controller output
    assert np.allclose(trace[:, 27:31], 0.5) and np.all(trace[:, 31:41] == 0.0)
    assert summary["final"]["position_m"] == pytest.approx(trace[-1, 1:4].tolist(), abs=1e-8)
    assert abs(summary["final"]["position_m"][2] + 3.0) > 1e-3  # the rotors' thrust acted
    before = out.read_bytes()
    assert main([*args, "-o", str(out)]) == 2  # exists, no --force
    err = capsys.readouterr().err
    assert "exists" in err and "--force" in err and out.read_bytes() == before
    assert main([*args, "-o", str(out), "--force"]) == 0
    text = capsys.readouterr().out
    assert "open-loop replay" in text and "no verdict" in text and " m/s" in text


def test_cli_raw_columns_and_pwm_precedence(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``raw_K`` drives the output as the same pulse width would; with both columns the pulse
    width (what the board sent) wins."""
    pwm = _write_log(tmp_path / "pwm.csv", PWM4, _hover_rows(pwm=1530.0))
    raw_cols = ["t_s", "raw_0", "raw_1", "raw_2", "raw_3"]
    raw = _write_log(tmp_path / "raw.csv", raw_cols, [[r[0]] + [0.53] * 4 for r in _hover_rows()])
    both = _write_log(
        tmp_path / "both.csv", PWM4 + raw_cols[1:], [r + [0.9] * 4 for r in _hover_rows(pwm=1530.0)]
    )
    finals = []
    for log in (pwm, raw, both):
        code = main(["sim", "--airframe", str(QUAD), "--outputs-log", str(log),
                     "--start-altitude", "3", "--json"])  # fmt: skip
        assert code == 0
        finals.append(json.loads(capsys.readouterr().out)["final"]["position_m"])
    assert finals[0] == pytest.approx(finals[1], abs=1e-9) and finals[0] == finals[2]


BAD_LOGS = [
    # (name, columns, rows, what the one line must say)
    (
        "time-back",
        PWM4,
        [
            [0.0, 1500, 1500, 1500, 1500],
            [0.01, 1500, 1500, 1500, 1500],
            [0.01, 1500, 1500, 1500, 1500],
        ],
        ["row 3", "t_s", ":4:"],
    ),
    (
        "nan",
        PWM4,
        [[0.0, 1500, 1500, 1500, 1500], [0.01, 1500, math.nan, 1500, 1500]],
        ["row 2", "pwm_us_1", ":3:", "nan"],
    ),
    ("pwm-high", PWM4, [[0.0, 1500, 1500, 1500, 2100]], ["row 1", "pwm_us_3", "1000..2000"]),
    ("pwm-fraction", PWM4, [[0.0, 1500, 1500.5, 1500, 1500]], ["row 1", "pwm_us_1", "whole"]),
    (
        "raw-high",
        ["t_s", "raw_0", "raw_1", "raw_2", "raw_3"],
        [[0.0, 0.5, 0.5, 1.2, 0.5]],
        ["row 1", "raw_2", "0..1"],
    ),
    ("missing", PWM4[:4], [[0.0, 1500, 1500, 1500]], ["missing column pwm_us_3", "out 3"]),
    ("no-time", PWM4[1:], [[1500, 1500, 1500, 1500]], ["missing column t_s"]),
    (
        "beyond-board",
        [*PWM4, "pwm_us_14"],
        [[0.0, 1500, 1500, 1500, 1500, 1000]],
        ["pwm_us_14", "unknown output index 14"],
    ),
    (
        "beyond-airframe",
        [*PWM4, "pwm_us_5"],
        [[0.0, 1500, 1500, 1500, 1500, 1000], [0.01, 1500, 1500, 1500, 1500, 1200]],
        ["row 2", "pwm_us_5", "output 5", "drives nothing"],
    ),
    ("unknown", [*PWM4, "thrust"], [[0.0, 1500, 1500, 1500, 1500, 1]], ["unknown column 'thrust'"]),
    ("no-rows", PWM4, [], ["no rows"]),
]


@pytest.mark.parametrize("name,columns,rows,says", BAD_LOGS, ids=[b[0] for b in BAD_LOGS])
def test_cli_malformed_log_one_line_exit_2(
    name: str, columns: list[str], rows: list[list[float]], says: list[str], tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:  # fmt: skip
    log = _write_log(tmp_path / f"{name}.csv", columns, rows)
    out = tmp_path / "trace.csv"
    code = main(["sim", "--airframe", str(QUAD), "--outputs-log", str(log), "-o", str(out)])
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    for text in says:
        assert text in err, err
    assert str(log) in err and not out.exists()


def test_cli_malformed_row_after_blank_lines_and_many_blocks(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A log read in many blocks (1 kB each) with blank lines: the bad row is named by its row
    and its line, and every good block before it was replayed in order."""
    import flightmix.logs._readers as readers

    monkeypatch.setattr(readers, "CSV_BLOCK_BYTES", 1024)
    rows = [f"{0.0025 * i:.4f},1500,1500,1500,1500" for i in range(400)]
    rows[300] = "0.7500,1500,1500,9999,1500"
    text = ",".join(PWM4) + "\n\n" + "\n".join(rows[:10]) + "\n\n" + "\n".join(rows[10:]) + "\n"
    log = tmp_path / "log.csv"
    log.write_text(text)
    code = main(["sim", "--airframe", str(QUAD), "--outputs-log", str(log)])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert f"{log}:304: row 301: pwm_us_2: expected a whole number" in err, err
    rows[300] = "0.7500,1500,1500,1500,1500"
    log.write_text(",".join(PWM4) + "\n\n" + "\n".join(rows[:10]) + "\n\n" + "\n".join(rows[10:]))
    assert main(["sim", "--airframe", str(QUAD), "--outputs-log", str(log), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["rows"] == 400 and summary["t_end_s"] == pytest.approx(0.0025 * 399)


def test_cli_refuses_closed_loop_options(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = _write_log(tmp_path / "log.csv", PWM4, _hover_rows())
    base = ["sim", "--airframe", str(QUAD), "--outputs-log", str(log)]
    for extra, word in ((["quad_x"], "PARAMS"), (["--duration", "3"], "--duration"),
                        (["--start-altitude", "-2"], "--start-altitude")):  # fmt: skip
        assert main([*base, *extra]) == 2
        err = capsys.readouterr().err.strip()
        assert word in err and len(err.splitlines()) == 1, err
    assert main([*base, "--allocator", "px4"]) == 2
    assert "--allocator does not go with --outputs-log" in capsys.readouterr().err
    assert main(["sim", "--airframe", str(QUAD)]) == 2
    assert "PARAMS" in capsys.readouterr().err
    assert main(["sim", "quad_x", "--airframe", str(QUAD), "--start-altitude", "5"]) == 2
    assert "--start-altitude goes with --outputs-log" in capsys.readouterr().err


def test_cli_parquet_log(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pa = pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    csv = _write_log(tmp_path / "log.csv", PWM4, _hover_rows())
    rows = np.loadtxt(csv, delimiter=",", skiprows=1)  # the same numbers as the CSV's
    table = pa.table({c: rows[:, j] for j, c in enumerate(PWM4)})
    pq.write_table(table, tmp_path / "log.parquet")
    with pa.ipc.new_file(str(tmp_path / "log.arrow"), table.schema) as w:
        w.write_table(table)
    finals = []
    for log in (csv, tmp_path / "log.parquet", tmp_path / "log.arrow"):
        assert main(["sim", "--airframe", str(QUAD), "--outputs-log", str(log), "--json"]) == 0
        finals.append(json.loads(capsys.readouterr().out)["final"])
    assert finals[0] == finals[1] == finals[2]
    pq.write_table(table.drop(["pwm_us_2"]), tmp_path / "short.parquet")
    assert (
        main(["sim", "--airframe", str(QUAD), "--outputs-log", str(tmp_path / "short.parquet")])
        == 2
    )
    assert "missing column pwm_us_2" in capsys.readouterr().err
    bad = table.set_column(2, "pwm_us_1", pa.array(np.where(rows[:, 0] > 0.1, 900.0, 1500.0)))
    pq.write_table(bad, tmp_path / "bad.parquet")
    assert (
        main(["sim", "--airframe", str(QUAD), "--outputs-log", str(tmp_path / "bad.parquet")]) == 2
    )
    err = capsys.readouterr().err.strip()
    first_bad = int(np.argmax(rows[:, 0] > 0.1)) + 1
    assert err.endswith(f"bad.parquet: row {first_bad}: pwm_us_1: expected a whole number of "
                        "microseconds 1000..2000, got 900"), err  # fmt: skip

"""Pull and push times against the board emulator at the board's 1 kHz loop (issue 11 targets).

Run by hand: ``.venv/bin/python benchmarks/bench_board.py``. The emulator runs in its own
process (as the SIL board does), on loopback UDP. Targets: a full pull within 1.5 x the board's
own dump time (333 values at 1 kHz: 0.33 s); a push of a full custom mixer (about 130 values)
within 1 s with 5 % loss in both directions.
"""

from __future__ import annotations

import multiprocessing as mp
import statistics
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "board"))


def _serve(conn: Any, loss: float, seed: int) -> None:
    from board_emulator import BoardEmulator

    with BoardEmulator(loss_in=loss, loss_out=loss, seed=seed, imu_hz=400.0) as emu:
        conn.send(emu.address)
        while True:
            msg = conn.recv()
            if msg == "stop":
                break
            if msg == "reset":
                with emu.lock:
                    emu.ram = list(emu.stored)
                conn.send(True)
            elif msg == "dump_time":
                conn.send(emu.dump_time)


def _custom_mixer() -> Any:
    from flightmix.params import ParamSet

    values: dict[str, object] = {"PRIMARY_MIXER": 11, "USE_MOTOR_PARAM": 0}
    for k in range(10):
        values[f"PRI_MIXER_OUT_{k}"] = 2 if k < 8 else 1
        values[f"PRI_MIXER_PWM_{k}"] = 490.0 if k < 8 else 50.0
        for r in range(10):
            values[f"PRI_MIXER_{r}_{k}"] = round(0.01 * (r + 1) * (k + 1) - 0.3, 4)
    values.update({"FAILSAFE_THR": 0.3, "NUM_MOTORS": 8, "MOTOR_IDLE_THR": 0.12})
    return ParamSet.from_mapping(values)


def main() -> None:
    from flightmix.board import BoardLink, UdpTransport, push_params

    ctx = mp.get_context("spawn")
    for loss in (0.0, 0.05):
        parent, child = ctx.Pipe()
        proc = ctx.Process(target=_serve, args=(child, loss, 7), daemon=True)
        proc.start()
        address = parent.recv()
        link = BoardLink(UdpTransport(*address))
        link.connect()
        pulls, list_pulls, dumps = [], [], []
        for _ in range(5):
            t = time.perf_counter()
            link.pull(method="list")  # the board's own dump, gaps filled by index
            list_pulls.append(time.perf_counter() - t)
            time.sleep(0.05)
            parent.send("dump_time")
            dumps.append(parent.recv())
            t = time.perf_counter()
            link.pull()  # the default: windowed reads by index
            pulls.append(time.perf_counter() - t)
        file = _custom_mixer()
        pushes, sets, phases = [], 0, []
        for _ in range(5):
            parent.send("reset")
            parent.recv()
            t = time.perf_counter()
            report = push_params(link, file)
            pushes.append(time.perf_counter() - t)
            sets = report.sets
            phases.append(report.seconds)
            assert report.ok, report.problems()
        dump = statistics.median(d for d in dumps if d) if any(dumps) else float("nan")
        pull = statistics.median(pulls)
        lpull = statistics.median(list_pulls)
        print(f"loss {loss:.0%} both ways:")
        print(f"  board's own dump time (333 values) median {dump:.3f} s")
        print(f"  pull by index median {pull:.3f} s (max {max(pulls):.3f}), {pull / dump:.2f} x")
        print(
            f"  pull by list  median {lpull:.3f} s (max {max(list_pulls):.3f}), "
            f"{lpull / dump:.2f} x"
        )
        print(
            f"  push of a custom mixer ({len(file)} values, {sets} sets, incl. pull, status, "
            f"sets, read-backs, re-pull) median {statistics.median(pushes):.3f} s "
            f"(max {max(pushes):.3f})"
        )
        for key in ("pull", "sets", "verify"):
            print(f"    {key}: median {statistics.median(p[key] for p in phases):.3f} s")
        parent.send("stop")
        proc.join(5)
        link.close()


if __name__ == "__main__":
    main()

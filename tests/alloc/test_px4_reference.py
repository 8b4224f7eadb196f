"""The ``px4`` strategy against PX4's own code: 216 cases computed by PX4-Autopilot main
(2026-03) ``ControlAllocationSequentialDesaturation`` (``tests/data/px4_alloc_examples.jsonl``),
through the compiled batch, the compiled single-command kernel and that kernel run as Python;
the older desaturation rules (arguments of the same kernel) miss them; and the expectations of
PX4's own unit tests of the allocator."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
from collections import defaultdict
from typing import Any

import numpy as np
import pytest

import flightmix
import flightmix.alloc._px4 as px4
from flightmix.alloc._strategies import strategy

DATA = pathlib.Path(__file__).resolve().parents[1] / "data" / "px4_alloc_examples.jsonl"
CASES: list[dict[str, Any]] = [json.loads(line) for line in DATA.read_text().splitlines() if line]
TOL = 1e-5


def groups() -> dict[tuple[str, int], list[dict[str, Any]]]:
    out: dict[tuple[str, int], list[dict[str, Any]]] = defaultdict(list)
    for c in CASES:
        out[(c["frame"], c["airmode"])].append(c)
    return out


def batch_errors(rules: px4.DesaturationRules = px4.PX4_RULES) -> np.ndarray:
    """Largest |flightmix - PX4| per case, through ``allocate_batch`` (one batch per frame and
    airmode) with the desaturation ``rules``."""
    errs = []
    for (_, airmode), cases in groups().items():
        c0 = cases[0]
        a = strategy("px4", c0["effectiveness"], c0["lower"], c0["upper"], airmode=airmode,
                     rules=rules)  # fmt: skip
        got = a.allocate_batch(np.array([c["wanted"] for c in cases])).commands
        want = np.array([c["px4"] for c in cases])
        errs.extend(np.abs(got - want).max(axis=1).tolist())
    return np.array(errs)


def test_the_file_is_what_its_readme_says() -> None:
    assert len(CASES) == 216
    assert {c["airmode"] for c in CASES} == {0, 1, 2}
    assert len({c["frame"] for c in CASES}) == 6


def test_every_case_through_the_batch() -> None:
    errs = batch_errors()
    assert errs.shape == (216,)
    assert errs.max() <= TOL, f"{int((errs > TOL).sum())} cases off, worst {errs.max():.3g}"


def test_every_case_through_the_compiled_single_command_loop() -> None:
    worst = 0.0
    for c in CASES:
        a = strategy("px4", c["effectiveness"], c["lower"], c["upper"], airmode=c["airmode"])
        worst = max(worst, float(np.abs(a.allocate(c["wanted"]).commands - c["px4"]).max()))
    assert worst <= TOL


_NO_JIT_SCRIPT = """
import json, sys
import numpy as np
from flightmix import jit
from flightmix.alloc._strategies import strategy
worst = 0.0
worst_batch = 0.0
cases = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
for c in cases:
    a = strategy("px4", c["effectiveness"], c["lower"], c["upper"], airmode=c["airmode"])
    worst = max(worst, float(np.abs(a.allocate(c["wanted"]).commands - c["px4"]).max()))
    batch = a.allocate_batch(np.array([c["wanted"]])).commands[0]
    worst_batch = max(worst_batch, float(np.abs(batch - c["px4"]).max()))
print(json.dumps({"have_jit": jit.HAVE_JIT, "loaded": jit.loaded(), "n": len(cases),
                  "worst": worst, "worst_batch": worst_batch}))
"""


def test_every_case_through_the_single_command_loop_as_python() -> None:
    """FLIGHTMIX_NO_JIT=1 in a fresh interpreter: the kernel and its batch wrapper run as
    Python give PX4's values."""
    env = dict(os.environ, FLIGHTMIX_NO_JIT="1")
    src = str(pathlib.Path(flightmix.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join([src, env.get("PYTHONPATH", "")])
    proc = subprocess.run(
        [sys.executable, "-c", _NO_JIT_SCRIPT, str(DATA)],
        capture_output=True, text=True, env=env, timeout=120, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout)
    assert got["have_jit"] is False and got["loaded"] is False
    assert got["n"] == 216
    assert got["worst"] <= TOL
    assert got["worst_batch"] <= TOL


def test_the_cases_catch_the_2019_participation_rule() -> None:
    """With FLT_EPSILON instead of 0.2 as the smallest entry that takes part, some of PX4's
    cases are missed by far more than the tolerance: the file tests rule (b)."""
    errs = batch_errors(px4.DesaturationRules(min_entry=px4.FLT_EPSILON))
    assert errs.max() > 0.1


def test_the_cases_catch_a_clamped_half_step() -> None:
    """Clamping the half step of an increase-only desaturation too (the old flightmix rule)
    misses PX4 by up to a whole actuator range: the file tests rule (a)."""
    errs = batch_errors(px4.DesaturationRules(clamp_half_step=True))
    assert errs.max() > 0.5
    assert (errs > TOL).sum() > 10


def test_the_rule_variants_are_one_kernel_in_batch_and_single_use() -> None:
    """Each rule variant gives the same bits one command at a time as in the batch."""
    c0 = next(c for c in CASES if c["airmode"] == 0)
    cases = [c for c in CASES if c["frame"] == c0["frame"] and c["airmode"] == 0]
    wanted = np.array([c["wanted"] for c in cases])
    for rules in (px4.DesaturationRules(min_entry=px4.FLT_EPSILON),
                  px4.DesaturationRules(clamp_half_step=True)):  # fmt: skip
        a = strategy("px4", c0["effectiveness"], c0["lower"], c0["upper"], rules=rules)
        batch = a.allocate_batch(wanted).commands
        assert np.array_equal(np.array([a.allocate(w).commands for w in wanted]), batch)


def test_issue_example_airmode_0_quad_x() -> None:
    """Airmode 0, quad X, normalised roll -0.75 and thrust -0.6: PX4 gives (1, 1, 0, 0)."""
    b = next(c for c in CASES if c["frame"] == "quad_x")["effectiveness"]
    a = strategy("px4", b, 0.0, 1.0, airmode=0)
    wanted = np.array([-0.6, -0.75, 0.0, 0.0]) / a.scale  # normalised -> physical
    assert np.allclose(a.allocate_batch(wanted[None]).commands[0], [1, 1, 0, 0], atol=1e-6)
    assert np.allclose(a.allocate(wanted).commands, [1, 1, 0, 0], atol=1e-6)


def test_normalised_mix_of_the_quad() -> None:
    """Quad X: thrust entries -1 (the mean magnitude is 1), roll and pitch scaled together (the
    root-mean-square per half of the actuators is 1), yaw's largest entry 1."""
    b = next(c for c in CASES if c["frame"] == "quad_x")["effectiveness"]
    m = strategy("px4", b, 0.0, 1.0).mix
    assert np.allclose(m[:, 0], -1.0)
    for col in (1, 2):
        assert np.sqrt(np.sum(m[:, col] ** 2) / 2.0) == pytest.approx(1.0)
    assert m[:, 3].max() == pytest.approx(1.0)
    tiny = np.array([[-0.25, 0.25, 0.25, 5e-5]] * 4)  # a yaw entry 2e-4 x the column maximum
    tiny[0, 3] = 0.25
    mix, _ = px4.normalised_mix(tiny)
    assert np.count_nonzero(mix[:, 3]) == 1  # entries under 1e-3 after scaling are dropped


# -- PX4's own unit tests (ControlAllocationSequentialDesaturationTest.cpp): quad X of unit
# arms, rotors (1, 1), (-1, 1), (-1, -1), (1, -1), moment ratios +1, -1, +1, -1, thrust
# coefficient 1, without roll/pitch/yaw normalisation; inputs (roll, pitch, yaw, thrust) in
# PX4's normalised units.
def px4_test_quad() -> np.ndarray:
    pos = np.array([[1.0, 1, 0], [-1, 1, 0], [-1, -1, 0], [1, -1, 0]])
    ratio = [1.0, -1.0, 1.0, -1.0]
    axis = np.array([0.0, 0.0, -1.0])
    b = np.zeros((6, 4))
    for i in range(4):  # ActuatorEffectivenessRotors: F = ct axis, M = p x F - ct km axis
        b[:3, i] = axis
        b[3:, i] = np.cross(pos[i], axis) - ratio[i] * axis
    return b


PX4_UNIT_TESTS = [  # (airmode, roll, pitch, yaw, thrust) -> outputs
    (0, 1.0, 0.0, 0.0, -0.5, (0.25, 0.25, 0.75, 0.75)),
    (0, 0.0, -1.0, 0.0, -0.5, (0.25, 0.75, 0.75, 0.25)),
    (0, 0.0, 0.0, -1.0, -0.5, (0.25, 0.75, 0.25, 0.75)),
    (0, -1.0, 0.0, 0.0, -1.0, (1.0, 1.0, 0.5, 0.5)),
    (0, 0.0, 1.0, 0.0, -1.0, (1.0, 0.5, 0.5, 1.0)),
    (0, 0.0, 0.0, 1.0, -1.0, (1.0, 0.7, 1.0, 0.7)),
    (0, 0.0, 0.0, -1.0, -1.0, (0.7, 1.0, 0.7, 1.0)),
    (0, 1.0, 0.0, 0.0, 0.0, (0.0, 0.0, 0.0, 0.0)),
    (0, 0.0, 0.0, 1.0, 0.0, (0.0, 0.0, 0.0, 0.0)),
    (1, 1.0, 0.0, 0.0, 0.0, (0.0, 0.0, 0.5, 0.5)),
    (1, 0.0, -1.0, 0.0, 0.0, (0.0, 0.5, 0.5, 0.0)),
    (1, 0.0, 0.0, 1.0, 0.0, (0.0, 0.0, 0.0, 0.0)),
    (2, 0.0, 1.0, 0.0, 0.0, (0.5, 0.0, 0.0, 0.5)),
    (2, 0.0, 0.0, 1.0, 0.0, (0.5, 0.0, 0.5, 0.0)),
    (2, 0.0, 0.0, -1.0, 0.0, (0.0, 0.5, 0.0, 0.5)),
    (0, 0.0, 0.0, 0.0, -0.75, (0.75, 0.75, 0.75, 0.75)),
    (0, 0.0, 0.0, 0.02, -0.75, (0.755, 0.745, 0.755, 0.745)),
    (0, 0.0, 0.0, 1.0, -0.75, (1.0, 0.5, 1.0, 0.5)),
    (0, 0.0, 0.1, 0.0, -0.75, (0.775, 0.725, 0.725, 0.775)),
    (0, 0.0, 0.0, 1.0, -3.2, (1.0, 1.0 - 2 * px4.YAW_MARGIN, 1.0, 1.0 - 2 * px4.YAW_MARGIN)),
    (0, 0.0, 2.0, 0.0, -3.0, (1.0, 0.0, 0.0, 1.0)),
]


@pytest.mark.parametrize(("airmode", "roll", "pitch", "yaw", "thrust", "outputs"), PX4_UNIT_TESTS)
def test_px4_unit_test_expectations(
    airmode: int, roll: float, pitch: float, yaw: float, thrust: float, outputs: tuple[float, ...]
) -> None:
    a = strategy("px4", px4_test_quad(), 0.0, 1.0, airmode=airmode, normalize_rpy=False)
    wanted = np.array([thrust, roll, pitch, yaw]) / a.scale
    assert np.allclose(a.allocate_batch(wanted[None]).commands[0], outputs, atol=1e-6)
    assert np.allclose(a.allocate(wanted).commands, outputs, atol=1e-6)


def test_collective_thrust_sweep_of_px4s_unit_test() -> None:
    a = strategy("px4", px4_test_quad(), 0.0, 1.0, normalize_rpy=False)
    t = np.linspace(0.0, 1.0, 11)
    wanted = np.zeros((11, 4))
    wanted[:, 0] = -t / a.scale[0]
    assert np.allclose(a.allocate_batch(wanted).commands, t[:, None] * np.ones(4), atol=1e-9)

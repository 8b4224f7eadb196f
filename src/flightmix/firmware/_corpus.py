"""Controller cases in the reference corpus format (docs/firmware/controller.md §13): read,
replay through :class:`~flightmix.firmware.FlightController`, write, compare.

A case file is JSON Lines; each line is one case::

    {"name": str, "params": {NAME: number}, "rho": float (optional), "steps": [step, ...],
     "expected": [record, ...] (optional; ignored by replay)}

Non-finite floats are the strings ``"nan"``, ``"inf"``, ``"-inf"`` (inputs and outputs). Parsing
checks every key and type and raises :class:`~flightmix.errors.ControllerInputError` with
``file:line: key: what is wrong``. The replay follows the corpus's processing order inside one
step: clock; armed/failsafe; rho; set_params; offboard; RC frame; command manager; cal_eq; cmd
injection; state; then, if imu, the time check and the controller.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from flightmix.errors import ControllerInputError, FlightmixError
from flightmix.firmware._flight_controller import (
    CommandRecord,
    FlightController,
    OffboardCommand,
    RCFrame,
    StateEstimate,
)

N = 10
_STEP_KEYS = frozenset(
    [
        "t_us",
        "armed",
        "failsafe",
        "rho",
        "set_params",
        "offboard",
        "rc",
        "cal_eq",
        "cmd",
        "state",
        "imu",
    ]
)
_CASE_KEYS = frozenset(["name", "params", "rho", "steps", "expected"])
#: Every key of an output record, in the corpus's order.
OUTPUT_KEYS = (
    "ran", "dt", "u", "cmd_active", "cmd_type", "cmd_value", "override", "offboard_active",
    "sticks", "switches", "rc_events", "errors", "max_thrust", "eq", "pid",
)  # fmt: skip


@dataclass(frozen=True, slots=True)
class Step:
    """One parsed step (see the module docstring); absent keys are None."""

    t_us: int
    armed: bool | None = None
    failsafe: bool | None = None
    rho: float | None = None
    set_params: Mapping[str, float | int] | None = None
    offboard: OffboardCommand | None = None
    rc: RCFrame | None = None
    cal_eq: bool = False
    cmd: CommandRecord | None = None
    state: StateEstimate | None = None
    imu: bool = True


@dataclass(frozen=True, slots=True)
class Case:
    """One parsed case: name, parameter overrides, initial air density, steps, and the expected
    records if the line had them (raw JSON values)."""

    name: str
    params: Mapping[str, float | int]
    rho: float | None
    steps: tuple[Step, ...]
    expected: tuple[Any, ...] | None = None
    line: int = 0


# -- reading --------------------------------------------------------------------------------------
class _Bad(Exception):
    def __init__(self, key: str, message: str) -> None:
        super().__init__(f"{key}: {message}")


def _desc(x: object) -> str:
    text = json.dumps(x) if not isinstance(x, float) or math.isfinite(x) else repr(x)
    return text if len(text) <= 40 else text[:37] + "..."


def _number(x: object, key: str) -> float:
    if isinstance(x, str) and x in ("nan", "inf", "-inf"):
        return float(x)
    if isinstance(x, bool) or not isinstance(x, int | float):
        raise _Bad(key, f"expected a number, got {_desc(x)}")
    v = float(x)
    if not math.isfinite(v):  # pragma: no cover - json gives finite floats (or NaN via 'NaN')
        return v
    return v


def _int(x: object, key: str) -> int:
    if isinstance(x, bool) or not isinstance(x, int):
        raise _Bad(key, f"expected an integer, got {_desc(x)}")
    return x


def _bool(x: object, key: str) -> bool:
    if not isinstance(x, bool):
        raise _Bad(key, f"expected true or false, got {_desc(x)}")
    return x


def _obj(x: object, key: str, allowed: Iterable[str] | None = None) -> dict[str, Any]:
    if not isinstance(x, dict):
        raise _Bad(key, f"expected an object, got {_desc(x)}")
    if allowed is not None:
        extra = sorted(set(x) - set(allowed))
        if extra:
            raise _Bad(f"{key}.{extra[0]}" if key else extra[0], "unknown key")
    return x


def _list(x: object, key: str, length: int | None = None, max_len: int | None = None) -> list[Any]:
    if not isinstance(x, list):
        raise _Bad(key, f"expected a list, got {_desc(x)}")
    if length is not None and len(x) != length:
        raise _Bad(key, f"expected {length} values, got {len(x)}")
    if max_len is not None and len(x) > max_len:
        raise _Bad(key, f"expected at most {max_len} values, got {len(x)}")
    return x


def _params(x: object, key: str) -> dict[str, float | int]:
    from flightmix.errors import ParamError
    from flightmix.params import coerce_value, spec_of

    out: dict[str, float | int] = {}
    for name, raw in _obj(x, key).items():
        try:
            spec = spec_of(name)
        except ParamError:
            raise _Bad(f"{key}.{name}", "the board has no parameter of that name") from None
        try:
            out[name] = coerce_value(spec.kind, raw)
        except ParamError as exc:
            raise _Bad(f"{key}.{name}", str(exc)) from None
    return out


def _required(d: Mapping[str, Any], name: str, key: str) -> Any:
    if name not in d:
        raise _Bad(f"{key}.{name}" if key else name, "missing")
    return d[name]


def _step(x: object, key: str) -> Step:
    d = _obj(x, key, _STEP_KEYS)
    t_us = _int(_required(d, "t_us", key), f"{key}.t_us")
    if t_us < 0:
        raise _Bad(f"{key}.t_us", f"expected a time >= 0 us, got {t_us}")
    kw: dict[str, Any] = {"t_us": t_us}
    for flag in ("armed", "failsafe", "cal_eq", "imu"):
        if flag in d:
            kw[flag] = _bool(d[flag], f"{key}.{flag}")
    if "rho" in d:
        kw["rho"] = _number(d["rho"], f"{key}.rho")
    if "set_params" in d:
        kw["set_params"] = _params(d["set_params"], f"{key}.set_params")
    if "offboard" in d:
        k = f"{key}.offboard"
        o = _obj(d["offboard"], k, ("mode", "u", "valid"))
        mode = _int(_required(o, "mode", k), f"{k}.mode")
        u = tuple(
            _number(v, f"{k}.u[{i}]")
            for i, v in enumerate(_list(_required(o, "u", k), f"{k}.u", N))
        )
        valid = tuple(
            _bool(v, f"{k}.valid[{i}]")
            for i, v in enumerate(_list(o.get("valid", [True] * N), f"{k}.valid", N))
        )
        kw["offboard"] = OffboardCommand(mode, u, valid)
    if "rc" in d:
        k = f"{key}.rc"
        o = _obj(d["rc"], k, ("us", "normalised", "lost", "failsafe"))
        if ("us" in o) == ("normalised" in o):
            raise _Bad(f"{k}.us", "expected exactly one of 'us' and 'normalised'")
        pulses = normalised = None
        if "us" in o:
            pulses = tuple(
                _int(v, f"{k}.us[{i}]") for i, v in enumerate(_list(o["us"], f"{k}.us", max_len=24))
            )
        else:
            normalised = tuple(
                _number(v, f"{k}.normalised[{i}]")
                for i, v in enumerate(_list(o["normalised"], f"{k}.normalised", max_len=24))
            )
        kw["rc"] = RCFrame(
            pulses,
            normalised,
            _bool(o.get("lost", False), f"{k}.lost"),
            _bool(o.get("failsafe", False), f"{k}.failsafe"),
        )
    if "cmd" in d:
        k = f"{key}.cmd"
        o = _obj(d["cmd"], k, ("type", "value", "active"))
        types = []
        for i, v in enumerate(_list(_required(o, "type", k), f"{k}.type", N)):
            t = _int(v, f"{k}.type[{i}]")
            if not 0 <= t <= 3:
                raise _Bad(f"{k}.type[{i}]", f"expected a channel type 0..3, got {t}")
            types.append(t)
        values = tuple(
            _number(v, f"{k}.value[{i}]")
            for i, v in enumerate(_list(_required(o, "value", k), f"{k}.value", N))
        )
        active = tuple(
            _bool(v, f"{k}.active[{i}]")
            for i, v in enumerate(_list(_required(o, "active", k), f"{k}.active", N))
        )
        kw["cmd"] = CommandRecord(active, tuple(types), values)
    if "state" in d:
        kw["state"] = _state(d["state"], f"{key}.state")
    return Step(**kw)


def _state(x: object, key: str) -> StateEstimate:
    o = _obj(x, key, ("roll", "pitch", "yaw", "p", "q", "r", "quat"))
    rates = {n: _number(o.get(n, 0.0), f"{key}.{n}") for n in ("p", "q", "r")}
    if "quat" in o:
        if any(n in o for n in ("roll", "pitch", "yaw")):
            raise _Bad(f"{key}.quat", "give either quat or roll/pitch/yaw, not both")
        w, x_, y, z = (
            _number(v, f"{key}.quat[{i}]") for i, v in enumerate(_list(o["quat"], f"{key}.quat", 4))
        )
        return StateEstimate.from_quaternion(w, x_, y, z, **rates)
    angles = {n: _number(o.get(n, 0.0), f"{key}.{n}") for n in ("roll", "pitch", "yaw")}
    return StateEstimate(**angles, **rates)


def parse_case(obj: object) -> Case:
    """One case from its decoded JSON object; :class:`ControllerInputError` naming the key."""
    try:
        d = _obj(obj, "", _CASE_KEYS)
        name = _required(d, "name", "")
        if not isinstance(name, str):
            raise _Bad("name", f"expected a string, got {_desc(name)}")
        params = _params(d.get("params", {}), "params")
        rho = _number(d["rho"], "rho") if "rho" in d else None
        if rho is not None and not (math.isfinite(rho) and rho > 0):
            raise _Bad("rho", f"expected a positive finite air density, got {rho!r}")
        steps = tuple(
            _step(s, f"steps[{i}]") for i, s in enumerate(_list(_required(d, "steps", ""), "steps"))
        )
        expected = d.get("expected")
        if expected is not None:
            expected = tuple(_list(expected, "expected", len(steps)))
    except _Bad as exc:
        raise ControllerInputError(str(exc)) from None
    return Case(name, params, rho, steps, expected)


def read_cases(lines: Iterable[str], source: str = "<input>") -> Iterator[Case]:
    """Parse cases from JSON Lines (blank lines skipped); errors name ``source:line: key``.

    A generator: each line is parsed when the next case is asked for, and nothing of a line but
    its :class:`Case` is kept, so a file of any length is read in the memory of one case.
    """
    for number, text in enumerate(lines, start=1):
        if text.strip():
            yield _case_of_line(text, number, source)


def _case_of_line(text: str, number: int, source: str) -> Case:
    """The case on line ``number`` (its decoded JSON is dropped on return)."""
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ControllerInputError(f"{source}:{number}: not valid JSON ({exc.msg})") from None
    try:
        case = parse_case(obj)
    except ControllerInputError as exc:
        raise ControllerInputError(f"{source}:{number}: {exc}") from None
    return Case(case.name, case.params, case.rho, case.steps, case.expected, number)


# -- replay ---------------------------------------------------------------------------------------
def run_case(case: Case) -> list[dict[str, Any]]:
    """Replay ``case`` in the corpus's step order; one output record (§13 keys) per step."""
    return list(iter_case(case))


def iter_case(case: Case) -> Iterator[dict[str, Any]]:
    """Replay ``case`` as :func:`run_case` does, yielding each step's record as it is made (so a
    case of many steps is written without holding its records: a few kB each)."""
    kwargs: dict[str, Any] = {"loop_order": "corpus", "state_machine": False}
    if case.rho is not None:
        kwargs["rho"] = case.rho
    fc = FlightController(case.params, **kwargs)
    for i, step in enumerate(case.steps):
        try:
            _run_step(fc, step)
        except FlightmixError as exc:
            raise ControllerInputError(f"{case.name}: steps[{i}]: {exc}") from None
        yield fc.record()


def _run_step(fc: FlightController, step: Step) -> None:
    fc.begin_iteration(step.t_us)
    fc.set_flags(armed=step.armed, failsafe=step.failsafe)
    if step.rho is not None:
        fc.set_rho(step.rho)
    if step.set_params:
        fc.set_params(step.set_params)
    if step.offboard is not None:
        fc.receive_offboard(step.offboard)
    if step.rc is not None:
        fc.receive_rc(step.rc)
    fc.run_command_manager()
    if step.cal_eq:
        fc.calibrate_equilibrium_torques()
    if step.cmd is not None:
        fc.inject_command(step.cmd)
    if step.state is not None:
        fc.set_state(step.state)
    fc.run_controller(step.t_us, imu=step.imu)


# -- writing and comparing ------------------------------------------------------------------------
def jsonable(x: Any) -> Any:
    """``x`` with non-finite floats as the strings "nan", "inf", "-inf" (the corpus's form)."""
    if isinstance(x, float):
        if math.isfinite(x):
            return x
        return "nan" if x != x else ("inf" if x > 0 else "-inf")
    if isinstance(x, list | tuple):
        return [jsonable(v) for v in x]
    if isinstance(x, dict):
        return {k: jsonable(v) for k, v in x.items()}
    return x


def result_line(name: str, outputs: Sequence[Mapping[str, Any]]) -> str:
    """One line of a results file: ``{"name": ..., "outputs": [...]}`` (no newline)."""
    return json.dumps({"name": name, "outputs": jsonable(list(outputs))}, separators=(",", ":"))


def result_head(name: str) -> str:
    """The start of a results line, before its records: ``{"name":...,"outputs":[``.

    ``result_head(name)``, the :func:`record_text` of each record joined by ``,``, and ``]}``
    make exactly :func:`result_line`'s text, written a record at a time.

    >>> recs = [{"u": [0.5, float("nan")]}, {"u": [1, 2]}]
    >>> head = result_head("c")
    >>> head + ",".join(record_text(r) for r in recs) + "]}" == result_line("c", recs)
    True
    """
    return '{"name":' + json.dumps(name) + ',"outputs":['


def record_text(record: Mapping[str, Any]) -> str:
    """One output record as the results file writes it (compact JSON, non-finite as strings)."""
    return json.dumps(jsonable(dict(record)), separators=(",", ":"))


def _as_float(x: Any) -> float | None:
    if isinstance(x, str) and x in ("nan", "inf", "-inf"):
        return float(x)
    if isinstance(x, int | float) and not isinstance(x, bool):
        return float(x)
    return None


def differences(
    expected: Any, actual: Any, path: str = "", *, rel: float = 1e-5, abs_: float = 1e-6
) -> list[tuple[str, Any, Any, float]]:
    """Where ``actual`` differs from ``expected``: (path, expected, actual, error) for each leaf.

    Floats match within ``rel`` relative or ``abs_`` absolute (NaN matches NaN, infinities
    match themselves); other values must be equal. ``error`` is the absolute difference of two
    floats (0 for other mismatches, inf for NaN against a number).
    """
    out: list[tuple[str, Any, Any, float]] = []
    if isinstance(expected, dict) and isinstance(actual, dict):
        for key in expected.keys() | actual.keys():
            sub = f"{path}.{key}" if path else key
            if key not in actual or key not in expected:
                out.append((sub, expected.get(key), actual.get(key), math.inf))
            else:
                out.extend(differences(expected[key], actual[key], sub, rel=rel, abs_=abs_))
        return out
    if isinstance(expected, list) and isinstance(actual, list):
        if len(expected) != len(actual):
            return [(path, expected, actual, math.inf)]
        for i, (e, a) in enumerate(zip(expected, actual, strict=True)):
            out.extend(differences(e, a, f"{path}[{i}]", rel=rel, abs_=abs_))
        return out
    fe, fa = _as_float(expected), _as_float(actual)
    if (
        fe is not None
        and fa is not None
        and not isinstance(expected, bool)
        and not isinstance(actual, bool)
    ):
        if math.isnan(fe) or math.isnan(fa):
            return [] if math.isnan(fe) and math.isnan(fa) else [(path, expected, actual, math.inf)]
        if fe == fa:
            return []
        err = abs(fe - fa)
        if err <= abs_ or err <= rel * abs(fe):
            return []
        return [(path, expected, actual, err)]
    if expected != actual or type(expected) is not type(actual):
        return [(path, expected, actual, 0.0)]
    return []

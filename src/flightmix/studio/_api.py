"""The studio's JSON API as pure handlers: a request body (a dict) in, a response (a dict) out.

No HTTP here (:mod:`flightmix.studio._server` serves these). Each handler calls the library the
way the matching command does, and returns the object that command's ``--json`` prints
(``design``, ``check``, ``authority``, ``sim``), plus what the page needs to draw. Bad input
raises a :class:`~flightmix.errors.FlightmixError` whose one line is the command's
(:func:`error_body` turns it into the 400 answer, with the field and line it names).

The airframe text is named ``airframe`` in messages, a parameter file's text ``params.yaml``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import replace
from importlib import resources
from pathlib import PurePosixPath
from typing import TYPE_CHECKING, Any

from flightmix.errors import FlightmixError, StudioRequestError, one_line

if TYPE_CHECKING:  # pragma: no cover
    from flightmix.model import Airframe
    from flightmix.params import ParamSet

#: How messages name the airframe text and the parameter text of a request.
AIRFRAME_SOURCE = "airframe"
PARAMS_SOURCE = "params.yaml"
#: At most this many samples of a flight's trace are sent.
MAX_TRACE_SAMPLES = 600
#: Monte-Carlo runs the studio flies at most.
MAX_MONTE_CARLO = 500
#: The mixer inputs shown in the matrix.
INPUTS = ("Fx", "Fy", "Fz", "Qx", "Qy", "Qz")
#: One line for each built-in scenario (the page's picker).
SCENARIO_DESCRIPTIONS: Mapping[str, str] = {
    "hover": "arm, climb to 2 m and hold it",
    "roll-step": "hover, then a step in the roll angle",
    "pitch-step": "hover, then a step in the pitch angle",
    "yaw-step": "hover, then a step in the yaw rate",
    "drop": "released in the air, catch itself",
    "motor-failure": "hover, then one motor stops",
    "fw-roll-step": "fixed wing: a step in the roll angle",
    "fw-pitch-step": "fixed wing: a step in the pitch angle",
    "fw-yaw-step": "fixed wing: a step in the yaw rate",
}


# -- request fields --------------------------------------------------------------------------
def text_field(body: Mapping[str, Any], name: str, *, required: bool = True) -> str | None:
    """The text field ``name`` of ``body`` (``None`` when absent and not required)."""
    value = body.get(name)
    if value is None:
        if required:
            raise StudioRequestError(f"{name}: missing (expected text)")
        return None
    if not isinstance(value, str):
        raise StudioRequestError(f"{name}: expected text, got {_json_type(value)}")
    return value


def outputs_field(body: Mapping[str, Any], name: str = "failed") -> list[int]:
    """A list of board outputs 0..9 (``failed``), sorted, without repeats."""
    value = body.get(name)
    if value is None:
        return []
    if not isinstance(value, list) or not all(
        isinstance(v, int) and not isinstance(v, bool) for v in value
    ):
        raise StudioRequestError(f"{name}: expected a list of output numbers like [0, 2]")
    for v in value:
        if not 0 <= v <= 9:
            raise StudioRequestError(f"{name}: output {v} is not a mixer output 0..9")
    return sorted(set(value))


def give_up_field(body: Mapping[str, Any]) -> list[str]:
    """``give_up``: the axes a degraded mixer gives up (only ``Qz``)."""
    value = body.get("give_up")
    if value is None:
        return []
    if not isinstance(value, list) or not all(v == "Qz" for v in value):
        raise StudioRequestError('give_up: expected [] or ["Qz"]')
    return sorted(set(value))


def board_field(body: Mapping[str, Any]) -> str:
    """``board``: the flight controller (default the CLI's)."""
    from flightmix.firmware import BOARDS, DEFAULT_BOARD

    value = body.get("board")
    if value is None:
        return DEFAULT_BOARD
    if not isinstance(value, str) or value not in BOARDS:
        raise StudioRequestError(f"board: expected one of {', '.join(sorted(BOARDS))}")
    return value


def _int_field(body: Mapping[str, Any], name: str, default: int | None) -> int | None:
    value = body.get(name)
    if value is None:
        return default
    if not isinstance(value, int) or isinstance(value, bool):
        raise StudioRequestError(f"{name}: expected a whole number, got {_json_type(value)}")
    return value


def _json_type(value: object) -> str:
    names = {
        bool: "true/false",
        int: "a number",
        float: "a number",
        str: "text",
        list: "a list",
        dict: "an object",
    }
    return names.get(type(value), type(value).__name__)


def airframe_of(text: str) -> Airframe:
    """The airframe of an airframe file's text (messages name it ``airframe``)."""
    from flightmix.formats import loads_airframe

    return loads_airframe(text, AIRFRAME_SOURCE, default_name="airframe")


def params_of(text: str) -> ParamSet:
    """The parameter set of a parameter file's text (messages name it ``params.yaml``)."""
    from flightmix.params import loads_params

    return loads_params(text, PARAMS_SOURCE)


# -- errors and JSON ----------------------------------------------------------------------------
_LOCATED = re.compile(r"^(?P<source>[^:\n]+):(?P<line>\d+): (?P<rest>.*)$", re.S)
_FIELD = re.compile(
    r"^(?P<field>[A-Za-z_][A-Za-z0-9_]*(\[\d+\])*(\.[A-Za-z_][A-Za-z0-9_]*(\[\d+\])*)*):"
)


def error_body(exc: FlightmixError) -> dict[str, Any]:
    """The 400 answer for ``exc``: its one line, and the field path and line it names when the
    message has the ``FILE:LINE: FIELD: ...`` form (``airframe:34: rotors[2].spin: ...``)."""
    message = one_line(str(exc))
    line: int | None = None
    field: str | None = None
    rest = message
    located = _LOCATED.match(message)
    if located is not None:
        line = int(located.group("line"))
        rest = located.group("rest")
    elif not isinstance(exc, StudioRequestError):
        # a whole-file finding of the page's text, "airframe: battery_max_v: missing", names
        # the file's field (a request's own field, "airframe: expected text", stays the field)
        for source in (AIRFRAME_SOURCE, PARAMS_SOURCE):
            if rest.startswith(source + ": "):
                rest = rest[len(source) + 2 :]
                break
    named = _FIELD.match(rest)
    if named is not None:
        field = named.group("field")
    body: dict[str, Any] = {"error": message, "field": field, "line": line}
    if isinstance(exc, StudioRequestError):
        body.update(exc.extra)
    return body


def finite(data: Any) -> Any:
    """``data`` as plain JSON: numpy numbers and arrays become Python ones, tuples lists, and a
    number that is not finite ``None`` (JSON has no NaN)."""
    if isinstance(data, dict):
        return {str(k): finite(v) for k, v in data.items()}
    if isinstance(data, list | tuple):
        return [finite(v) for v in data]
    if isinstance(data, bool) or data is None or isinstance(data, str | int):
        return data
    if isinstance(data, float):
        return data if math.isfinite(data) else None
    tolist = getattr(data, "tolist", None)
    if tolist is not None:  # numpy scalars and arrays
        return finite(tolist())
    return data


def finite_object(data: Mapping[str, Any]) -> dict[str, Any]:
    """:func:`finite` of a JSON object."""
    out: dict[str, Any] = finite(dict(data))
    return out


# -- examples ----------------------------------------------------------------------------------
def example_texts() -> dict[str, str]:
    """The example airframe files shipped in the package: stem -> text, sorted by stem."""
    folder = resources.files("flightmix.studio").joinpath("airframes")
    out: dict[str, str] = {}
    for entry in sorted(folder.iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".yaml"):
            out[entry.name[: -len(".yaml")]] = entry.read_text(encoding="utf-8")
    return out


def examples(files: Sequence[Mapping[str, str]] = (), board: str | None = None) -> dict[str, Any]:
    """``GET /api/examples``: the example airframes (parsed), the canned mixers, the built-in
    scenarios, the files of DIR (``files``) and the board the studio talks to, if any."""
    import yaml

    from flightmix.params import CANNED_NAMES, dumps_params
    from flightmix.resolve import canned_params
    from flightmix.sim import BUILTIN

    texts = example_texts()
    airframes = []
    for name, text in texts.items():
        data = yaml.safe_load(text)
        airframes.append(
            {
                "name": name,
                "title": str(data.get("name", name)),
                "description": " ".join(str(data.get("description", "")).split()),
                "airframe": data,
            }
        )
    canned = []
    for mixer_id, stem in enumerate(CANNED_NAMES):
        canned.append({
            "name": stem.upper(), "id": mixer_id, "airframe": stem if stem in texts else None,
            "params": dumps_params(canned_params(mixer_id)),
        })  # fmt: skip
    scenarios = [{"name": n, "description": SCENARIO_DESCRIPTIONS.get(n, n)} for n in BUILTIN]
    return finite_object(
        {
            "airframes": airframes,
            "canned": canned,
            "scenarios": scenarios,
            "files": [dict(f) for f in files],
            "board": None if board is None else {"target": board},
        }
    )


# -- airframe ----------------------------------------------------------------------------------
def airframe(body: Mapping[str, Any]) -> dict[str, Any]:
    """``POST /api/airframe``: the airframe read and validated, and its top view's layout."""
    af = airframe_of(text_field(body, "airframe") or "")
    return finite_object(
        {"airframe": af.to_dict(), "layout": layout(af), "warnings": list(af.warnings)}
    )


def layout(af: Airframe) -> dict[str, Any]:
    """What the top view draws: each rotor (output, name, position, radius, spin, axis; ``label``
    is the name the commands give it: the design report, ``sim``'s outputs, ``authority``), each
    surface, the CG, and the half-span (metres: the largest |x| or |y| plus a radius)."""
    rotors = []
    span = 0.0
    for i, r in enumerate(af.rotors):
        prop = r.propeller if r.propeller is not None else af.propeller
        radius = prop.diameter_m / 2.0
        x, y, z = r.position_m
        span = max(span, abs(x) + radius, abs(y) + radius)
        rotors.append(
            {
                "output": r.output,
                "name": r.name or f"rotor {i + 1}",
                "label": r.name or f"rotor{i}",
                "x_m": x,
                "y_m": y,
                "z_m": z,
                "radius_m": radius,
                "spin": r.spin,
                "axis": list(r.axis),
            }
        )
    surfaces = [{"output": s.output, "name": s.name} for s in af.surfaces]
    return {"rotors": rotors, "surfaces": surfaces, "cg": [0.0, 0.0], "span_m": span}


# -- design ------------------------------------------------------------------------------------
def design(body: Mapping[str, Any]) -> dict[str, Any]:
    """``POST /api/design``: ``flightmix design AIRFRAME --json`` (with ``--failed``,
    ``--give-up``, ``--board``), the parameter file it writes, the matrix as the page shows it,
    the design's text report and what ``flightmix check`` says of the file."""
    from flightmix.design import design_mixer, redesigned
    from flightmix.params import dumps_params

    af = airframe_of(text_field(body, "airframe") or "")
    failed = outputs_field(body)
    give_up = give_up_field(body)
    board = board_field(body)
    degraded = None
    if failed or give_up:
        degraded = redesigned(af, failed=failed, give_up=give_up, board=board)
        if degraded.refused is not None:
            return finite_object(
                {
                    "params": None,
                    "matrix": None,
                    "hover_throttle": None,
                    "report": {
                        "refused": degraded.refused,
                        "output": None,
                        "failed": failed,
                        "give_up": give_up,
                    },
                    "report_text": degraded.refused,
                    "findings": [],
                    "refused": degraded.refused,
                }
            )
        assert degraded.design is not None
        made = degraded.design
        report = degraded.report
    else:
        made = design_mixer(af, board=board)
        report = made.report
    params = made.params
    text = dumps_params(params)
    warnings = list(made.warnings)
    if degraded is not None:
        warnings.extend(degraded.loud)
    found = _check_report(text, af, board, failed, give_up)
    data = report.to_dict()
    data["warnings"] = warnings
    data["output"] = None
    data["merged_from"] = None
    data["parameter_count"] = len(params)
    if degraded is not None:
        data["redesign"] = {**degraded.data, "notes": list(degraded.notes)}
    return finite_object(
        {
            "params": text,
            "matrix": _matrix(data),
            "hover_throttle": _hover_throttle(data),
            "report": data,
            "report_text": report.text(with_warnings=True),
            "findings": [f.to_json() for f in found.findings],
            "refused": None,
        }
    )


def _matrix(report: Mapping[str, Any]) -> dict[str, Any]:
    """The design report's matrix as the page shows it: the six inputs by the driven outputs."""
    m = report["matrix"]
    values = m["values"][: len(INPUTS)]
    types = m["output_types"]
    driven = [
        k
        for k in range(len(m["columns"]))
        if types[k] != "aux" or any(row[k] != 0.0 for row in values)
    ]
    return {
        "inputs": list(INPUTS),
        "outputs": driven,
        "values": [[row[k] for k in driven] for row in values],
        "types": [types[k] for k in driven],
        "pwm_rates_hz": [m["pwm_rate_hz"][k] for k in driven],
    }


def _hover_throttle(report: Mapping[str, Any]) -> list[float | None] | None:
    """The hover throttle (0..1) of each driven output, from the report's hover."""
    hover = report.get("hover")
    if not hover:
        return None
    by_output = {
        a["output"]: raw for a, raw in zip(report["actuators"], hover["raw"], strict=False)
    }
    return [by_output.get(k) for k in _matrix(report)["outputs"]]


# -- check -------------------------------------------------------------------------------------
def check(body: Mapping[str, Any]) -> dict[str, Any]:
    """``POST /api/check``: ``flightmix check PARAMS [--airframe A] [--failed ..] [--give-up
    Qz] --json``'s findings, their counts and the summary line."""
    from flightmix.check import Severity
    from flightmix.check._render import summary_line

    text = text_field(body, "params") or ""
    airframe_text = text_field(body, "airframe", required=False)
    failed = outputs_field(body)
    give_up = give_up_field(body)
    board = board_field(body)
    if (failed or give_up) and airframe_text is None:
        raise StudioRequestError(
            "failed/give_up: no airframe; give the airframe the mixer was designed from"
        )
    af = None if airframe_text is None else airframe_of(airframe_text)
    report = _check_report(text, af, board, failed, give_up)
    return finite_object(
        {
            **report.to_json(),
            "counts": {s.value: report.count(s) for s in Severity},
            "summary": summary_line(report),
        }
    )


def _check_report(
    text: str, af: Airframe | None, board: str, failed: Sequence[int], give_up: Sequence[str]
) -> Any:
    """:func:`flightmix.check.check_text` of a parameter text, as ``flightmix check`` runs it
    (a declared degraded mixer against the airframe without its failed rotors)."""
    from flightmix.check import check_text

    if af is None or not (failed or give_up):
        return check_text(text, PARAMS_SOURCE, board=board, airframe=af)
    from flightmix.analysis import failed_airframe
    from flightmix.check import declare, scan_text

    failed_airframe(af, list(failed), list(give_up))  # a bad failed list first
    declared = declare(
        af, scan_text(text, PARAMS_SOURCE).params, failed=list(failed), give_up=list(give_up)
    )
    report = check_text(text, PARAMS_SOURCE, board=board, airframe=declared.expected)
    return replace(report, findings=tuple(declared.excuse(report.findings)))


# -- authority ---------------------------------------------------------------------------------
def authority(body: Mapping[str, Any]) -> dict[str, Any]:
    """``POST /api/authority``: ``flightmix authority TARGET --json`` of the airframe (the mixer
    designed for it, hover at its weight) or of a parameter file, plus, per motor, what its
    failure leaves (``failures``: controllable or not, and the verdict)."""
    from flightmix.analysis import analyse, collective_for, vehicle_of_source
    from flightmix.resolve import airframe_source, params_source

    airframe_text = text_field(body, "airframe", required=False)
    failed = outputs_field(body)
    if airframe_text is not None:
        af = airframe_of(airframe_text)
        source = airframe_source(af, name=af.name)
    else:
        params_text = text_field(body, "params", required=False)
        if params_text is None:
            raise StudioRequestError("airframe: missing (give the airframe text, or params)")
        source = params_source(params_of(params_text), name=PARAMS_SOURCE)
    vehicle = vehicle_of_source(source)
    mixer = source.mixer
    assert mixer is not None  # vehicle_of_source refuses a source without one
    fz = collective_for(vehicle)
    result = analyse(vehicle, mixer, fz, failed=failed)
    data = result.to_dict()
    data["failures"] = _failures(vehicle, mixer, fz)
    return finite_object(data)


def _failures(vehicle: Any, mixer: Any, fz: float) -> list[dict[str, Any]]:
    """Hover after each motor's failure alone: one entry per output the mixer drives as a
    motor."""
    from flightmix.analysis import analyse
    from flightmix.firmware import OutputType

    table = mixer.primary
    motors = [] if table is None else [
        k for k, kind in enumerate(table.output_types) if kind == OutputType.MOTOR
    ]  # fmt: skip
    out = []
    for k in motors:
        hover = analyse(vehicle, mixer, fz, failed=[k], strategies=("optimal",)).hover
        out.append({"output": k, "controllable": hover.controllable,
                    "feasible": hover.feasible, "verdict": hover.verdict()})  # fmt: skip
    return out


# -- sim ---------------------------------------------------------------------------------------
def sim(body: Mapping[str, Any]) -> dict[str, Any]:
    """``POST /api/sim``: ``flightmix sim PARAMS --airframe A --scenario S --json`` (one flight,
    with its trace downsampled to at most :data:`MAX_TRACE_SAMPLES`), or with ``monte_carlo``
    N the ``--monte-carlo N --seed S --json`` object. The preflight check's errors refuse the
    flight (400, the findings listed), as the command does."""
    from flightmix.firmware import Mixer

    params = params_of(text_field(body, "params") or "")
    af = airframe_of(text_field(body, "airframe") or "")
    scenario = _scenario(body)
    n = _int_field(body, "monte_carlo", None)
    seed = _int_field(body, "seed", 0)
    assert seed is not None
    if n is not None and not 1 <= n <= MAX_MONTE_CARLO:
        raise StudioRequestError(f"monte_carlo: expected 1..{MAX_MONTE_CARLO} flights, got {n}")
    names = {"scenario": scenario.name, "airframe": af.name, "airframe_file": AIRFRAME_SOURCE,
             "params": PARAMS_SOURCE}  # fmt: skip
    mixer = Mixer(params) if n is None else None
    grounded = _preflight(params, af, scenario, mixer, names)
    if grounded is not None:
        return grounded
    if n is not None:
        return _monte_carlo(params, af, scenario, n, seed, names)
    from flightmix.sim import simulate

    result = simulate(mixer, af, scenario)
    data = {**names, **result.to_json(), "flew": result.flew, "trace": trace(result)}
    return finite_object(data)


def _scenario_of_text(text: str, file: str | None) -> Any:
    """A scenario file's ``text``; its messages name ``file`` (default ``scenario.yaml``), and
    its name, when the file gives none, is the file's stem (as ``flightmix sim`` names it)."""
    from flightmix.sim import loads_scenario

    source = file or "scenario.yaml"
    return loads_scenario(text, source, default_name=PurePosixPath(source).stem or "scenario")


def _scenario(body: Mapping[str, Any]) -> Any:
    """The scenario to fly: a scenario file's text (``scenario_text``, read from DIR by the page
    with ``/api/file``; ``scenario_file`` names it in messages) or a built-in ``scenario``."""
    from flightmix.sim import builtin_scenario

    text = text_field(body, "scenario_text", required=False)
    if text is not None:
        scenario = _scenario_of_text(text, text_field(body, "scenario_file", required=False))
    else:
        name = text_field(body, "scenario", required=False) or "hover"
        scenario = builtin_scenario(name)  # an unknown name: the command's one line
    duration = body.get("duration_s")
    if duration is not None:
        if isinstance(duration, bool) or not isinstance(duration, int | float):
            raise StudioRequestError("duration_s: expected a number of seconds")
        if not 0.0 < float(duration) <= 600.0:
            raise StudioRequestError(f"duration_s: expected 0 < seconds <= 600, got {duration:g}")
        scenario = scenario.with_duration(float(duration))
    return scenario


def _preflight(
    params: Any, af: Any, scenario: Any, mixer: Any, names: Mapping[str, Any]
) -> dict[str, Any] | None:
    """Refuse (:class:`~flightmix.errors.StudioRequestError` with the findings) or ground (the
    did-not-take-off answer) before flying, as ``flightmix sim`` does; ``None``: fly."""
    from flightmix.sim import preflight

    pre = preflight(params, af, scenario, mixer=mixer)
    if pre.errors:
        n = len(pre.errors)
        first = pre.errors[0]
        raise StudioRequestError(
            f"sim: the preflight check found {n} error{'s' * (n != 1)} in {PARAMS_SOURCE} on "
            f"the airframe {af.name} (first: {first.rule}: {first.text()}): not flown; fix them",
            {"findings": [f.to_json() for f in pre.errors],
             "warnings": [f.to_json() for f in pre.warnings]},
        )  # fmt: skip
    if pre.lift is not None and not pre.lift.passed:
        reason = (
            f"the rotors give at most {pre.lift.value:.4g} N upward at full throttle on a full "
            f"battery, less than the weight, {pre.lift.limit:.4g} N ({af.mass_kg:g} kg): "
            "not flown"
        )
        return finite_object({
            **names, "verdict": "did-not-take-off", "flew": False, "checked": True,
            "reason": reason, "criteria": [pre.lift.to_json()], "trace": None,
        })  # fmt: skip
    return None


def _monte_carlo(
    params: Any, af: Any, scenario: Any, n: int, seed: int, names: Mapping[str, Any]
) -> dict[str, Any]:
    from flightmix.sim import monte_carlo

    mc = monte_carlo(params, af, scenario, n, seed=seed, engine="local", workers=1)
    counts: dict[str, int] = {}
    for o in mc.outcomes:
        counts[o.verdict] = counts.get(o.verdict, 0) + 1
    return finite_object({
        **names, "checked": True, "n": mc.n, "flown": mc.flown, "seed": mc.seed,
        "verdicts": counts,
        "worst": [{**c.to_json(), "variant": i} for c, i in mc.worst()],
        "failures": [
            {"variant": o.index, "verdict": o.verdict, "reason": o.reason} for o in mc.failures
        ],
    })  # fmt: skip


def trace(result: Any) -> dict[str, Any]:
    """A flight's trace for the page's plots, at most :data:`MAX_TRACE_SAMPLES` samples: time
    (s), roll/pitch/yaw (degrees), NED position (m), and each driven output's raw value."""
    import numpy as np

    n = len(result.t_s)
    step = max(1, -(-n // MAX_TRACE_SAMPLES))
    rows = np.arange(0, n, step)
    if n and rows[-1] != n - 1:
        rows = np.append(rows[: MAX_TRACE_SAMPLES - 1], n - 1)
    raw = np.asarray(result.raw)
    driven = [k for k in range(min(raw.shape[1], 10)) if np.any(raw[:, k] != 0.0)] if n else []
    labels = dict(zip(result.motor_outputs, result.rotor_labels, strict=False))
    return {
        "t_s": result.t_s[rows],
        "attitude_deg": np.degrees(result.euler_rad[rows]),
        "position_ned_m": result.position_m[rows],
        "outputs": raw[rows][:, driven] if driven else [[] for _ in rows],
        "output_numbers": driven,
        "output_names": [labels.get(k, f"out{k}") for k in driven],
    }

"""Scenario files: a YAML timeline read into a :class:`~flightmix.sim.Scenario`.

The format is documented in ``docs/scenarios.md``; in short::

    flightmix_scenario: 1          # optional format version
    name: gusty-hover
    duration_s: 10
    initial: {position_m: [0, 0, 0], euler_rad: [0, 0, 0]}
    allow_tilt: false
    vehicle: multirotor            # multirotor, fixed-wing or any (default)
    events:
      - {t_s: 0, rc: {us: [1500, 1500, 2000, 1500, 1000, 1000, 1000, 1000]}}
      - {t_s: 0, offboard: {mode: angle, roll: 0, pitch: 0, yaw_rate: 0}}
      - {t_s: 0, altitude: 2.0}
      - {t_s: 0.05, arm: true}
      - {t_s: 4, gust: {velocity_m_s: [0, 4, 0], duration_s: 2}}

Errors are one line naming the file, the line and the field:
``gust.yaml:9: events[4].gust.duration_s: expected a positive number of seconds, got -2``.

A scenario file lists events as long as the flight, so it streams: there is no limit on its
size. :func:`load_scenario` feeds the YAML parser a block of the file at a time
(:class:`~flightmix.textio.TextStream`) and turns each item of the top-level ``events`` list into
its :class:`~flightmix.sim.Event` as soon as it is parsed, so neither the text nor the
YAML node tree of the whole file is ever held. Memory is one block (1 MB) plus the events
themselves, which the simulation needs: about 0.8 kB per event, against some 6.4 kB when the
whole file was composed (a 20 MB file of 265,000 RC events loads in 36 s with a peak resident
set of 243 MB; ``benchmarks/bench_streaming.py``). An event with a mistake stops the reading at
its line.
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Callable
from typing import Any, cast

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from flightmix.errors import ScenarioError, located
from flightmix.sim._scenario import (
    OFFBOARD_MODES,
    VEHICLE_CLASSES,
    Event,
    InitialState,
    Scenario,
)
from flightmix.textio import TextStream, close_matches
from flightmix.yamlnodes import (
    FAST_PARSE_CHARS,
    HAVE_LIBYAML,
    MAX_INT_DIGITS,
    _GuardedLoader,
    _LimitError,
    _problem,
    node_line,
)

if HAVE_LIBYAML:
    from flightmix.yamlnodes import _FastGuardedLoader

FORMAT_VERSION = 1
_TOP = (
    "flightmix_scenario",
    "name",
    "description",
    "duration_s",
    "initial",
    "allow_tilt",
    "vehicle",
    "events",
    "field_altitude_m",
    "firmware_air_density",
    "firmware_battery_v",
)
_INITIAL = ("position_m", "velocity_m_s", "euler_rad", "rates_rad_s")
_KINDS = (
    "arm", "disarm", "rc", "offboard", "set", "motor", "battery", "wind", "gust", "altitude",
    "step",
)  # fmt: skip
_OFFBOARD_FIELDS = {
    0: (),
    1: ("roll_rate", "pitch_rate", "yaw_rate"),
    2: ("roll", "pitch", "yaw_rate"),
}
_SIGNALS = ("roll", "pitch", "yaw_rate")


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Read the scenario file at ``path``, streaming it (any size; see the module docstring).

    Raises
    ------
    ScenarioError
        The file cannot be read or is wrong (one line naming file, line and field).
    """
    with TextStream(path, ScenarioError) as stream:
        source = stream.source
        name = os.path.splitext(os.path.basename(source))[0]
        reader = _Reader(source)
        root, events = _compose_streaming(stream, stream.size, reader)
        if root is None and stream.blank:
            raise ScenarioError(located(source, None, "the file is empty"))
        return reader.scenario(root, name, events)


def loads_scenario(
    text: str, source: str = "<string>", *, default_name: str = "scenario"
) -> Scenario:
    """Read a scenario from YAML ``text``; see :func:`load_scenario`."""
    reader = _Reader(source)
    root, events = _compose_streaming(text, len(text), reader)
    return reader.scenario(root, default_name, events)


def _compose_streaming(
    stream: str | TextStream, size: int, reader: _Reader
) -> tuple[Node | None, _Streamed]:
    """The document's node tree, except the items of the top-level ``events`` list, each made
    into its event by ``reader`` as soon as it is parsed (with the guards of
    :func:`flightmix.yamlnodes.compose`: the same one-line errors for malformed YAML)."""
    streamed = _Streamed()

    def item(node: Node, index: int) -> None:
        streamed.events.append(reader.event(node, f"events[{index}]"))

    kind: type[Any] = _StreamingLoader
    if HAVE_LIBYAML and size > FAST_PARSE_CHARS:
        kind = _FastStreamingLoader
    loader: Any = None
    try:
        loader = kind(stream, item)
        root = cast(Node | None, loader.get_single_node())
    except _LimitError as exc:
        raise ScenarioError(
            located(reader.source, exc.line, f"malformed YAML: {exc.problem}")
        ) from None
    except yaml.YAMLError as exc:
        line, problem = _problem(exc, "", False)
        raise ScenarioError(located(reader.source, line, f"malformed YAML: {problem}")) from None
    except RecursionError:
        raise ScenarioError(
            located(reader.source, None, "malformed YAML: nested too deeply")
        ) from None
    finally:
        if loader is not None:
            loader.dispose()
    streamed.nodes = loader.streamed_nodes
    return root, streamed


class _Streamed:
    """The events made while parsing, and the (empty) ``events`` nodes they came from."""

    def __init__(self) -> None:
        self.events: list[Event] = []
        self.nodes: list[SequenceNode] = []


class _StreamEvents:
    """Composer methods that hand each item of the top-level ``events`` list to a callback
    instead of keeping it in the tree (mixed in before a guarded loader of
    :mod:`flightmix.yamlnodes`, whose ``_depth`` counts the nesting)."""

    _depth: int
    _on_item: Callable[[Node, int], None]
    _stream_next: bool
    streamed_nodes: list[SequenceNode]

    def _start_streaming(self, on_item: Callable[[Node, int], None]) -> None:
        self._on_item = on_item
        self._stream_next = False
        self.streamed_nodes = []

    def compose_node(self, parent: Node | None, index: Any) -> Node:
        this: Any = self
        if (
            self._depth == 1
            and isinstance(parent, MappingNode)
            and isinstance(index, ScalarNode)
            and index.value == "events"
            and this.check_event(yaml.SequenceStartEvent)
            and this.peek_event().anchor is None
        ):
            self._stream_next = True
        return cast(Node, super().compose_node(parent, index))  # type: ignore[misc]

    def compose_sequence_node(self, anchor: Any) -> SequenceNode:
        this: Any = self
        if not self._stream_next:
            return cast(SequenceNode, super().compose_sequence_node(anchor))  # type: ignore[misc]
        self._stream_next = False
        start = this.get_event()
        tag = start.tag
        if tag is None or tag == "!":
            tag = this.resolve(SequenceNode, None, start.implicit)
        node = SequenceNode(tag, [], start.start_mark, None, flow_style=start.flow_style)
        index = 0
        while not this.check_event(yaml.SequenceEndEvent):
            self._on_item(this.compose_node(node, index), index)
            index += 1
        node.end_mark = this.get_event().end_mark
        self.streamed_nodes.append(node)
        return node


class _StreamingLoader(_StreamEvents, _GuardedLoader):
    def __init__(self, stream: Any, on_item: Callable[[Node, int], None]) -> None:
        _GuardedLoader.__init__(self, stream, MAX_INT_DIGITS)
        self._start_streaming(on_item)


if HAVE_LIBYAML:

    class _FastStreamingLoader(_StreamEvents, _FastGuardedLoader):
        def __init__(self, stream: Any, on_item: Callable[[Node, int], None]) -> None:
            _FastGuardedLoader.__init__(self, stream, MAX_INT_DIGITS)
            self._start_streaming(on_item)


class _Reader:
    def __init__(self, source: str) -> None:
        self.source = source
        self.constructor = yaml.constructor.SafeConstructor()

    def error(self, node: Node | None, path: str, message: str) -> ScenarioError:
        line = None if node is None else node_line(node)
        return ScenarioError(located(self.source, line, f"{path}: {message}" if path else message))

    def mapping(self, node: Node | None, path: str, allowed: tuple[str, ...]) -> dict[str, Node]:
        if not isinstance(node, MappingNode):
            raise self.error(node, path or "top level", "expected a mapping")
        out: dict[str, Node] = {}
        for k, v in node.value:
            if not isinstance(k, ScalarNode):
                raise self.error(k, path or "top level", "keys must be names")
            key = str(k.value)
            child = f"{path}.{key}" if path else key
            if key not in allowed:
                close = close_matches(key, allowed, n=1, cutoff=0.6)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                raise self.error(k, child, f"unknown field{hint} (fields: {', '.join(allowed)})")
            if key in out:
                raise self.error(k, child, "given twice")
            out[key] = v
        return out

    def scalar(self, node: Node) -> Any:
        if not isinstance(node, ScalarNode):
            return None
        try:
            return self.constructor.construct_object(node)
        except yaml.YAMLError:
            return node.value
        finally:  # the constructor caches every node it saw: a streamed file's would pile up
            self.constructor.constructed_objects.pop(node, None)

    def number(self, node: Node, path: str, what: str = "a number") -> float:
        raw = self.scalar(node)
        if isinstance(raw, str):
            with contextlib.suppress(ValueError):
                raw = float(raw)
        if isinstance(raw, bool) or not isinstance(raw, int | float) or not math.isfinite(raw):
            shown = raw if isinstance(node, ScalarNode) else "a list or mapping"
            raise self.error(node, path, f"expected {what}, got {shown!r}")
        return float(raw)

    def integer(self, node: Node, path: str, what: str) -> int:
        x = self.number(node, path, what)
        if not x.is_integer():
            raise self.error(node, path, f"expected {what}, got {x:g}")
        return int(x)

    def flag(self, node: Node, path: str) -> bool:
        raw = self.scalar(node)
        if not isinstance(raw, bool):
            raise self.error(node, path, f"expected true or false, got {raw!r}")
        return raw

    def numbers(self, node: Node, path: str, n: int | None, what: str) -> list[float]:
        if not isinstance(node, SequenceNode):
            raise self.error(node, path, f"expected a list ({what})")
        if n is not None and len(node.value) != n:
            raise self.error(node, path, f"expected {n} numbers ({what}), got {len(node.value)}")
        return [self.number(v, f"{path}[{i}]") for i, v in enumerate(node.value)]

    def vector(self, node: Node, path: str) -> tuple[float, float, float]:
        a, b, c = self.numbers(node, path, 3, "x, y, z")
        return (a, b, c)

    # -- the document ------------------------------------------------------------------------
    def scenario(
        self, root: Node | None, default_name: str, streamed: _Streamed | None = None
    ) -> Scenario:
        if root is None:
            raise ScenarioError(located(self.source, None, "empty file: expected a scenario"))
        top = self.mapping(root, "", _TOP)
        if "flightmix_scenario" in top:
            v = self.integer(top["flightmix_scenario"], "flightmix_scenario", "format version 1")
            if v != FORMAT_VERSION:
                raise self.error(
                    top["flightmix_scenario"], "flightmix_scenario", f"unknown version {v}"
                )
        name = default_name
        if "name" in top:
            raw = self.scalar(top["name"])
            if not isinstance(raw, str) or not raw.strip():
                raise self.error(top["name"], "name", f"expected a text, got {raw!r}")
            name = raw.strip()
        duration = 10.0
        if "duration_s" in top:
            duration = self.number(top["duration_s"], "duration_s")
            if not 0.0 < duration <= 3600.0:
                raise self.error(
                    top["duration_s"],
                    "duration_s",
                    f"expected 0 < seconds <= 3600, got {duration:g}",
                )
        initial = InitialState()
        if "initial" in top:
            m = self.mapping(top["initial"], "initial", _INITIAL)
            vals = {k: self.vector(v, f"initial.{k}") for k, v in m.items()}
            initial = InitialState(**vals)
            if initial.position_m[2] > 0.0:
                raise self.error(
                    m["position_m"], "initial.position_m[2]",
                    f"below the ground (z is down; 0 is the ground), got {initial.position_m[2]:g}",
                )  # fmt: skip
        allow_tilt = self.flag(top["allow_tilt"], "allow_tilt") if "allow_tilt" in top else False
        vehicle = "any"
        if "vehicle" in top:
            vehicle = str(self.scalar(top["vehicle"]))
            if vehicle not in VEHICLE_CLASSES:
                raise self.error(
                    top["vehicle"], "vehicle",
                    f"expected one of {', '.join(VEHICLE_CLASSES)}, got {vehicle!r}",
                )  # fmt: skip
        events: list[Event] = []
        if "events" in top and not (
            isinstance(top["events"], ScalarNode) and self.scalar(top["events"]) is None
        ):
            node = top["events"]
            if not isinstance(node, SequenceNode):
                raise self.error(node, "events", "expected a list of events")
            if streamed is not None and any(node is n for n in streamed.nodes):
                events = streamed.events  # made while parsing (only one "events" key is given)
            for i, item in enumerate(node.value):
                events.append(self.event(item, f"events[{i}]"))
        sensed = {
            key: self.number(top[key], key)
            for key in ("field_altitude_m", "firmware_air_density", "firmware_battery_v")
            if key in top
        }
        try:
            return Scenario(
                name, duration, initial, tuple(events), allow_tilt, vehicle,
                field_altitude_m=sensed.get("field_altitude_m"),
                firmware_air_density=sensed.get("firmware_air_density"),
                firmware_battery_v=sensed.get("firmware_battery_v"),
            )  # fmt: skip
        except ScenarioError as exc:  # the firmware's environment: name the line
            key = str(exc).split(":")[0].split(",")[0]
            if key not in sensed:
                raise
            raise self.error(top[key], key, str(exc).split(": ", 1)[-1]) from None

    def event(self, node: Node, path: str) -> Event:
        m = self.mapping(node, path, ("t_s", "label", *_KINDS))
        if "t_s" not in m:
            raise self.error(node, path, "missing field 't_s' (time of the event, s)")
        t = self.number(m["t_s"], f"{path}.t_s", "a time in seconds")
        if t < 0.0:
            raise self.error(m["t_s"], f"{path}.t_s", f"expected a time >= 0, got {t:g}")
        label = ""
        if "label" in m:
            label = str(self.scalar(m["label"]) or "")
        kinds = [k for k in m if k in _KINDS]
        if len(kinds) != 1:
            raise self.error(
                node, path, f"expected exactly one of {', '.join(_KINDS)}, got {len(kinds)}"
            )
        kind = kinds[0]
        body = m[kind]
        where = f"{path}.{kind}"
        data = getattr(self, f"_{kind}")(body, where)
        return Event(t, kind, data, label)

    # -- event bodies ------------------------------------------------------------------------
    def _arm(self, node: Node, path: str) -> dict[str, Any]:
        if not self.flag(node, path):
            raise self.error(node, path, "expected true (use disarm: true to disarm)")
        return {}

    _disarm = _arm

    def _rc(self, node: Node, path: str) -> dict[str, Any]:
        m = self.mapping(node, path, ("us", "normalised", "lost"))
        if "lost" in m and self.flag(m["lost"], f"{path}.lost"):
            return {"lost": True}
        if ("us" in m) == ("normalised" in m):
            raise self.error(node, path, "give us (pulses) or normalised (0..1), one of the two")
        if "us" in m:
            us = self.numbers(m["us"], f"{path}.us", None, "pulse per channel, microseconds")
        else:
            norm = self.numbers(m["normalised"], f"{path}.normalised", None, "0..1 per channel")
            us = [round(1000.0 + 1000.0 * v) for v in norm]
        if not 1 <= len(us) <= 24:
            raise self.error(node, path, f"expected 1..24 channels, got {len(us)}")
        for i, v in enumerate(us):
            if not float(v).is_integer():
                raise self.error(node, f"{path}.us[{i}]", f"expected whole microseconds, got {v:g}")
            if not 0 <= v <= 3000:
                raise self.error(node, f"{path}.us[{i}]", f"expected 0..3000 us, got {v:g}")
        return {"us": [int(v) for v in us]}

    def _offboard(self, node: Node, path: str) -> dict[str, Any]:
        allowed = (
            "mode",
            "u",
            "valid",
            "throttle",
            "stop",
            *sorted({f for v in _OFFBOARD_FIELDS.values() for f in v}),
        )
        m = self.mapping(node, path, allowed)
        if "stop" in m and self.flag(m["stop"], f"{path}.stop"):
            return {"stop": True}
        if "mode" not in m:
            raise self.error(node, path, "missing field 'mode' (passthrough, rate or angle)")
        raw = self.scalar(m["mode"])
        mode = OFFBOARD_MODES.get(str(raw).strip().lower()) if isinstance(raw, str) else raw
        if isinstance(mode, bool) or mode not in (0, 1, 2):
            raise self.error(
                m["mode"],
                f"{path}.mode",
                f"expected passthrough, rate or angle (0, 1, 2), got {raw!r}",
            )
        u = [0.0] * 10
        if "u" in m:
            given = self.numbers(m["u"], f"{path}.u", None, "Fx, Fy, Fz, Qx, Qy, Qz, u6..u9")
            if len(given) > 10:
                raise self.error(m["u"], f"{path}.u", f"at most 10 values, got {len(given)}")
            u[: len(given)] = given
        for k, name in enumerate(_OFFBOARD_FIELDS[int(mode)]):
            if name in m:
                u[3 + k] = self.number(m[name], f"{path}.{name}")
        for name in m:
            if (
                name not in ("mode", "u", "valid", "throttle", "stop")
                and name not in _OFFBOARD_FIELDS[int(mode)]
            ):
                raise self.error(m[name], f"{path}.{name}", f"not a field of mode {raw}")
        if "throttle" in m:
            u[2] = self.number(m["throttle"], f"{path}.throttle")
        valid = [True] * 10
        if "valid" in m:
            if not isinstance(m["valid"], SequenceNode) or len(m["valid"].value) != 10:
                raise self.error(m["valid"], f"{path}.valid", "expected 10 true/false flags")
            valid = [self.flag(v, f"{path}.valid[{i}]") for i, v in enumerate(m["valid"].value)]
        return {"mode": int(mode), "u": u, "valid": valid}

    def _set(self, node: Node, path: str) -> dict[str, Any]:
        from flightmix.params import SCHEMA

        if not isinstance(node, MappingNode) or not node.value:
            raise self.error(node, path, "expected a mapping of parameter names to values")
        out = {}
        for k, v in node.value:
            name = str(k.value)
            if name not in SCHEMA:
                close = close_matches(name, list(SCHEMA), n=1, cutoff=0.6)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                raise self.error(k, f"{path}.{name}", f"not a board parameter{hint}")
            out[name] = self.number(v, f"{path}.{name}")
        return out

    def _motor(self, node: Node, path: str) -> dict[str, Any]:
        m = self.mapping(node, path, ("output", "thrust"))
        for key in ("output", "thrust"):
            if key not in m:
                raise self.error(node, path, f"missing field {key!r}")
        out = self.integer(m["output"], f"{path}.output", "an output channel 0..9")
        if not 0 <= out <= 9:
            raise self.error(m["output"], f"{path}.output", f"expected 0..9, got {out}")
        thrust = self.number(m["thrust"], f"{path}.thrust")
        if not 0.0 <= thrust <= 1.0:
            raise self.error(
                m["thrust"], f"{path}.thrust", f"expected a fraction 0..1 kept, got {thrust:g}"
            )
        return {"output": out, "thrust": thrust}

    def _battery(self, node: Node, path: str) -> dict[str, Any]:
        m = self.mapping(node, path, ("voltage_v",))
        if "voltage_v" not in m:
            raise self.error(node, path, "missing field 'voltage_v'")
        v = self.number(m["voltage_v"], f"{path}.voltage_v")
        if v <= 0.0:
            raise self.error(
                m["voltage_v"], f"{path}.voltage_v", f"expected a positive voltage, got {v:g}"
            )
        return {"voltage_v": v}

    def _wind(self, node: Node, path: str) -> dict[str, Any]:
        return {"velocity_m_s": list(self.vector(node, path))}

    def _gust(self, node: Node, path: str) -> dict[str, Any]:
        m = self.mapping(node, path, ("velocity_m_s", "duration_s"))
        for key in ("velocity_m_s", "duration_s"):
            if key not in m:
                raise self.error(node, path, f"missing field {key!r}")
        d = self.number(m["duration_s"], f"{path}.duration_s")
        if d <= 0.0:
            raise self.error(
                m["duration_s"],
                f"{path}.duration_s",
                f"expected a positive number of seconds, got {d:g}",
            )
        return {
            "velocity_m_s": list(self.vector(m["velocity_m_s"], f"{path}.velocity_m_s")),
            "duration_s": d,
        }

    def _altitude(self, node: Node, path: str) -> dict[str, Any]:
        if isinstance(node, ScalarNode) and self.scalar(node) is None:
            return {"altitude_m": None}
        h = self.number(node, path, "an altitude in metres (or null: off)")
        if h < 0.0:
            raise self.error(node, path, f"expected an altitude >= 0 m, got {h:g}")
        return {"altitude_m": h}

    def _step(self, node: Node, path: str) -> dict[str, Any]:
        m = self.mapping(node, path, ("signal", "target"))
        for key in ("signal", "target"):
            if key not in m:
                raise self.error(node, path, f"missing field {key!r}")
        sig = self.scalar(m["signal"])
        if sig not in _SIGNALS:
            raise self.error(
                m["signal"], f"{path}.signal", f"expected one of {', '.join(_SIGNALS)}, got {sig!r}"
            )
        return {"signal": sig, "target": self.number(m["target"], f"{path}.target")}

"""The design report: what :func:`~flightmix.design.design_mixer` found, as text and JSON.

:class:`DesignReport` is a view of a :class:`~flightmix.design.Design` (it holds nothing of its
own); the hover and thrust figures it shows are :mod:`flightmix.design._hover`'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from flightmix.analysis import Authority
from flightmix.design._gains import gains_json, gains_section
from flightmix.design._hover import HoverReport, ThrustReport, balance_text
from flightmix.design._maths import Controllability
from flightmix.firmware import MixerTable, format_matrix
from flightmix.model import AXIS_NAMES, GRAVITY, INPUT_LABELS
from flightmix.model import WRENCH_AXES as AXES
from flightmix.params import N_MIXER_OUTPUTS

if TYPE_CHECKING:  # pragma: no cover
    from flightmix.design._design import Design

__all__ = ["DesignReport", "Failure"]

#: One torque axis of the design's authority: ``(axis, negative, positive, limited by -,
#: limited by +)`` (N m, signed; actuator labels).
AxisFigures = tuple[str, float | None, float | None, str | None, str | None]


@dataclass(frozen=True)
class Failure:
    """What a degraded design (``flightmix design --failed/--give-up/--inverse``, see
    :func:`flightmix.design.redesigned`) was made for, for its report.

    Attributes
    ----------
    failed
        ``(label, output)`` of each failed rotor (no longer in the design's actuators; its
        output is AUX, undriven).
    give_up
        The axes left uncontrolled (``("Qz",)``).
    inverse
        ``pinv`` or ``max-authority``.
    notes
        The verdict and figures of the redesign (one line each).
    """

    failed: tuple[tuple[str, int], ...] = ()
    give_up: tuple[str, ...] = ()
    inverse: str = "pinv"
    notes: tuple[str, ...] = ()

    def describe(self, n_rotors: int) -> str:
        """One line: what the design is for.

        >>> for part in Failure((("rotor0", 0),), ("Qz",)).describe(5).split("; "):
        ...     print(part)
        degraded design: rotor0 (out 0) failed (output AUX, not driven)
        the mixer of the 5 rotors left
        Qz given up (not controlled: the vehicle will spin)
        """
        parts = []
        if self.failed:
            gone = ", ".join(f"{label} (out {out})" for label, out in self.failed)
            parts.append(f"{gone} failed (output AUX, not driven)")
            parts.append(f"the mixer of the {n_rotors} rotors left")
        if self.give_up:
            parts.append(
                f"{', '.join(self.give_up)} given up (not controlled: the vehicle will spin)"
            )
        if self.inverse != "pinv":
            parts.append(f"{self.inverse} inverse")
        head = "degraded design" if self.failed or self.give_up else "redesigned mixer"
        return f"{head}: {'; '.join(parts)}"


class DesignReport:
    """What :func:`design_mixer` found, rendered: :meth:`text` and :meth:`to_dict`.

    A view of a :class:`~flightmix.design.Design`: every attribute is the design's. With a
    ``failure`` it is a degraded design's report and says what it was made for.
    """

    def __init__(self, design: Design, failure: Failure | None = None) -> None:
        self.design = design
        self.failure = failure

    @property
    def name(self) -> str:
        """The airframe's name."""
        return self.design.airframe.name

    @property
    def source(self) -> str | None:
        """The airframe file."""
        return self.design.airframe.source

    @property
    def normalised(self) -> bool:
        """Normalised form (``USE_MOTOR_PARAM = 0``)."""
        return self.design.normalised

    @property
    def secondary(self) -> bool:
        """The secondary mixer."""
        return self.design.secondary

    @property
    def actuators(self) -> tuple[dict[str, Any], ...]:
        """One description per actuator."""
        return self.design.actuators

    @property
    def effectiveness(self) -> NDArray[np.float64]:
        """Physical effectiveness (6, n)."""
        return self.design.effectiveness

    @property
    def normalised_effectiveness(self) -> NDArray[np.float64]:
        """Normalised effectiveness (6, n)."""
        return self.design.normalised_effectiveness

    @property
    def units(self) -> tuple[float, ...]:
        """Axis units U (6,)."""
        return tuple(float(u) for u in self.design.units)

    @property
    def table(self) -> MixerTable:
        """The mixer table."""
        return self.design.table

    @property
    def controllability(self) -> Controllability:
        """Rank, condition numbers, controlled axes."""
        return self.design.controllability

    @property
    def hover(self) -> HoverReport | None:
        """Hover at the vehicle mass."""
        return self.design.hover

    @property
    def hover_note(self) -> str | None:
        """A remark about hover."""
        return self.design.hover_note

    @property
    def thrust(self) -> ThrustReport | None:
        """Maximum thrust."""
        return self.design.thrust

    @property
    def authority(self) -> Authority:
        """The torque authority (:func:`flightmix.analysis.authority`)."""
        return self.design.authority

    def authority_axes(self) -> list[AxisFigures]:
        """``(axis, negative, positive, limited by -, limited by +)`` for Qx, Qy, Qz from
        :attr:`authority` (the torque in N m the airframe gets at the limits,
        ``Design.authority_nm``; the labels of the actuators that hold them); ``None`` figures
        for an axis the mixer does not control."""
        a = self.authority
        labels = dict(
            zip(self.design.airframe.outputs(), self.design.airframe.actuator_labels(), strict=True)
        )
        out: list[AxisFigures] = []
        for k, axis in enumerate(AXES[3:]):
            if axis not in self.controllability.controlled:
                out.append((axis, None, None, None, None))
                continue
            lo, hi = a.axis_limited_by[k]
            out.append(
                (
                    axis,
                    float(self.design.authority_nm[k, 0]),
                    float(self.design.authority_nm[k, 1]),
                    None if lo is None else labels.get(lo),
                    None if hi is None else labels.get(hi),
                )
            )
        return out

    @property
    def authority_note(self) -> str | None:
        """A remark about the authority."""
        return self.design.authority_note

    @property
    def parameter_count(self) -> int:
        """How many parameters the design writes."""
        return len(self.design.params)

    @property
    def warnings(self) -> tuple[str, ...]:
        """Everything worth knowing before flying."""
        return self.design.warnings

    # -- text -----------------------------------------------------------------------------------
    def text(self, *, with_warnings: bool = True) -> str:
        """The report as readable text; its warnings at the end unless ``with_warnings`` is
        false (the command line prints them on stderr instead, once)."""
        lines = self._heading_lines()
        for section in (
            self._actuator_lines,
            self._effectiveness_lines,
            self._table_lines,
            self._controllability_lines,
            self._hover_lines,
            self._authority_lines,
        ):
            lines.append("")
            lines.extend(section())
        fail = self.failure
        if fail is not None and fail.notes:
            lines.append("")
            lines.append("verdict of the redesign:")
            lines.extend(f"  {n}" for n in fail.notes)
        lines.extend(gains_section(self.design))
        lines.append("")
        lines.append(f"{self.parameter_count} parameters")
        if self.warnings and with_warnings:
            lines.append("")
            lines.append("warnings:")
            lines.extend(f"  {w}" for w in self.warnings)
        return "\n".join(lines)

    def _heading_lines(self) -> list[str]:
        """The airframe, the slot and form of the mixer, and what a degraded design is for."""
        slot = "secondary" if self.secondary else "primary"
        form = (
            "normalised units (USE_MOTOR_PARAM = 0, like the canned mixers)"
            if self.normalised
            else "physical units (USE_MOTOR_PARAM = 1: N and N m in, Omega^2 to the motors)"
        )
        src = f" ({self.source})" if self.source else ""
        lines = [f"airframe {self.name}{src}: custom {slot} mixer, {form}"]
        if self.failure is not None:
            n_rotors = sum(1 for a in self.actuators if a["kind"] == "rotor")
            lines.append(self.failure.describe(n_rotors))
        return lines

    def _actuator_lines(self) -> list[str]:
        """One line per actuator (and per failed rotor of a degraded design)."""
        lines = ["actuators:"]
        width = max([10] + [len(a["label"]) for a in self.actuators])
        for a in self.actuators:
            where = (
                f"  {a['label']:<{width}} out{a['output']} {a['type']:<5} {a['pwm_rate_hz']:g} Hz"
            )
            if a["kind"] == "rotor":
                pos = ", ".join(f"{x:g}" for x in a["position_m"])
                axis = ", ".join(f"{x:.4g}" for x in a["axis"])
                where += f"  {a['spin']:<3} at ({pos}) m, thrust axis ({axis})"
            else:
                tq = ", ".join(f"{x:g}" for x in a["torque_per_unit"])
                fc = ", ".join(f"{x:g}" for x in a["force_per_unit"])
                where += f"  torque ({tq}) N m, force ({fc}) N per unit"
            lines.append(where)
        for label, out in () if self.failure is None else self.failure.failed:
            lines.append(f"  {label:<{width}} out{out} FAILED: not driven (output type aux)")
        return lines

    def _effectiveness_lines(self) -> list[str]:
        """The physical and the normalised effectiveness matrices."""
        cols = [f"out{a['output']}" for a in self.actuators]
        units = ", ".join(f"{a} {u:.5g}" for a, u in zip(AXES, self.units, strict=True))
        return [
            "effectiveness (wrench per unit command: per Omega^2 in rad^2/s^2 for rotors, "
            "per unit deflection for servos; N and N m):",
            _indent(format_matrix(self.effectiveness, AXES, cols, digits=5)),
            "normalised effectiveness (unit free; 1 = full range of an actuator; axis units "
            f"N or N m: {units}):",
            _indent(format_matrix(self.normalised_effectiveness, AXES, cols, digits=5)),
        ]

    def _table_lines(self) -> list[str]:
        """The mixer as the board holds it: inputs x outputs, with the header."""
        prefix = "SEC" if self.secondary else "PRI"
        unit = (
            "throttle fraction per unit command"
            if self.normalised
            else "Omega^2 per N or N m for motors, deflection per N m for servos"
        )
        matrix = format_matrix(
            self.table.matrix[:6],
            INPUT_LABELS[:6],
            [f"out{i}" for i in range(N_MIXER_OUTPUTS)],
            digits=7,
            header_rows=[
                ("type", [t.label for t in self.table.output_types]),
                ("Hz", [f"{r:g}" for r in self.table.pwm_rate_hz]),
            ],
        )
        return [
            f"mixer ({prefix}_MIXER_a_b: rows are inputs, columns outputs; {unit}):",
            _indent(matrix),
            "  (inputs u6..u9 and unused outputs are 0)",
        ]

    def _authority_lines(self) -> list[str]:
        """The torque authority of each torque axis."""
        lines = [
            f"torque authority at {self.authority.hover_note}, until an actuator leaves its range"
            + (f" ({self.authority_note})" if self.authority_note else "")
            + ":"
        ]
        for axis, negative, positive, lo, hi in self.authority_axes():
            if negative is None or positive is None:
                lines.append(f"  {axis}  not controlled")
                continue
            lines.append(
                f"  {axis}  {negative:+.4g} .. {positive:+.4g} N m"
                f"  (limited by {lo or '-'} / {hi or '-'})"
            )
        return lines

    def _controllability_lines(self) -> list[str]:
        c = self.controllability
        out = [
            f"controllability: rank {c.rank} of 6; condition number {c.condition_number:.4g} "
            f"(normalised), {c.physical_condition_number:.4g} (physical units)"
        ]
        out.append(f"  controlled: {', '.join(c.controlled) or 'none'}")
        given = () if self.failure is None else self.failure.give_up
        if any(a in c.uncontrolled for a in given):
            names = ", ".join(f"{a} ({AXIS_NAMES[AXES.index(a)]})" for a in given)
            flags = " ".join(f"--give-up {a}" for a in given)
            out.append(
                f"  not controlled: {names}: given up ({flags}): the mixer ignores these "
                "inputs; the vehicle will spin"
            )
        lost = [a for a in c.uncontrolled if a not in given]
        if lost:
            names = ", ".join(f"{a} ({AXIS_NAMES[AXES.index(a)]})" for a in lost)
            out.append(
                f"  not controlled: {names}: no actuator acts on these axes; the mixer "
                "ignores these inputs"
            )
        if c.coupled:
            out.append(
                f"  coupled: {', '.join(c.coupled)}: only reachable together with other axes; "
                "commands are approximated in the least-squares sense"
            )
        out.append(
            "  effectiveness x mixer = identity on the controlled axes "
            f"(largest error {c.identity_error:.2g})"
        )
        return out

    def _hover_lines(self) -> list[str]:
        h = self.hover
        out: list[str] = []
        if h is None:
            out.append(f"hover: {self.hover_note or 'not computed'}")
        else:
            mass = h.weight_n / GRAVITY
            out.append(
                f"hover at {mass:g} kg ({h.weight_n:.4g} N), through the firmware-equivalent "
                f"mixer, u = [{', '.join(f'{x:.6g}' for x in h.command)}]:"
            )
            rows = [("", ["out", "throttle", "pwm_us", "rad/s", "thrust N"])]
            rotors = [a for a in self.actuators if a["kind"] == "rotor"]
            for i, a in enumerate(rotors):
                rows.append(
                    (
                        a["label"],
                        [
                            str(a["output"]),
                            f"{h.raw[i]:.4f}",
                            str(h.pwm_us[i]),
                            f"{h.omega_rad_s[i]:.1f}",
                            f"{h.thrust_n[i]:.4g}",
                        ],
                    )
                )
            table = "\n".join(
                "  " + label.ljust(10) + "".join(c.rjust(10) for c in cells)
                for label, cells in rows
            )
            out.append(table)
            out.append(
                "  "
                + balance_text(h.wrench, h.weight_n)
                + ("; motors SATURATE" if h.saturated else "")
                + (f"; held at idle: {', '.join(h.at_idle)}" if h.at_idle else "")
                + (f"; idling (not used to hover): {', '.join(h.idling)}" if h.idling else "")
            )
            if self.hover_note:
                out.append(f"  {self.hover_note}")
        t = self.thrust
        if t is not None:
            out.append(
                f"maximum thrust (full battery): {t.total_n:.4g} N in all, {t.upward_n:.4g} N "
                f"upward (thrust/weight {t.thrust_to_weight:.3g}); per rotor "
                + ", ".join(f"{x:.4g}" for x in t.per_rotor_n)
                + " N"
            )
            out.append(
                "  firmware throttle scale NUM_MOTORS x T_max = "
                f"{t.firmware_throttle_scale_n:.4g} N (full RC throttle with USE_MOTOR_PARAM = 1,"
                " times RC_MAX_THR)"
            )
        return out

    # -- JSON -----------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The report as JSON-ready data (stable keys, see ``docs/airframe-format.md``)."""
        return {
            "airframe": self.name,
            "source": self.source,
            "form": "normalised" if self.normalised else "physical",
            "mixer": "secondary" if self.secondary else "primary",
            "use_motor_param": 0 if self.normalised else 1,
            "actuators": [dict(a) for a in self.actuators],
            "effectiveness": {
                "rows": list(AXES),
                "columns": [f"out{a['output']}" for a in self.actuators],
                "values": _rows(self.effectiveness),
                "normalised": _rows(self.normalised_effectiveness),
                "units": list(self.units),
            },
            "matrix": {
                "rows": list(INPUT_LABELS),
                "columns": [f"out{i}" for i in range(N_MIXER_OUTPUTS)],
                "output_types": [t.label for t in self.table.output_types],
                "pwm_rate_hz": [float(r) for r in self.table.pwm_rate_hz],
                "values": _rows(self.table.matrix),
            },
            "controllability": _controllability_json(self.controllability),
            "hover": None if self.hover is None else _hover_json(self.hover),
            "hover_note": self.hover_note,
            "max_thrust": None if self.thrust is None else _thrust_json(self.thrust),
            "torque_authority": {
                "at": self.authority.hover_note,
                "note": self.authority_note,
                "axes": {
                    axis: {
                        "negative_nm": negative,
                        "positive_nm": positive,
                        "limited_by": [lo, hi],
                    }
                    for axis, negative, positive, lo, hi in self.authority_axes()
                },
            },
            "gains": gains_json(self.design),
            "parameter_count": self.parameter_count,
            "warnings": list(self.warnings),
            "degraded": None if self.failure is None else _failure_json(self.failure),
        }


def _controllability_json(c: Controllability) -> dict[str, Any]:
    """The ``controllability`` object of :meth:`DesignReport.to_dict`."""
    return {
        "rank": c.rank,
        "condition_number": _finite_or_none(c.condition_number),
        "physical_condition_number": _finite_or_none(c.physical_condition_number),
        "singular_values": list(c.singular_values),
        "controlled": list(c.controlled),
        "uncontrolled": list(c.uncontrolled),
        "coupled": list(c.coupled),
        "identity_error": c.identity_error,
    }


def _hover_json(h: HoverReport) -> dict[str, Any]:
    """The ``hover`` object of :meth:`DesignReport.to_dict`."""
    return {
        "command": list(h.command),
        "raw": list(h.raw),
        "pwm_us": list(h.pwm_us),
        "omega_rad_s": list(h.omega_rad_s),
        "thrust_n": list(h.thrust_n),
        "wrench": list(h.wrench),
        "weight_n": h.weight_n,
        "thrust_error": h.thrust_error,
        "saturated": h.saturated,
        "at_idle": list(h.at_idle),
        "idling": list(h.idling),
        "feasible": h.feasible,
    }


def _thrust_json(t: ThrustReport) -> dict[str, Any]:
    """The ``max_thrust`` object of :meth:`DesignReport.to_dict`."""
    return {
        "per_rotor_n": list(t.per_rotor_n),
        "total_n": t.total_n,
        "upward_n": t.upward_n,
        "thrust_to_weight": t.thrust_to_weight,
        "firmware_throttle_scale_n": t.firmware_throttle_scale_n,
    }


def _failure_json(failure: Failure) -> dict[str, Any]:
    """The ``degraded`` object of :meth:`DesignReport.to_dict`."""
    return {
        "failed": [{"label": lab, "output": out} for lab, out in failure.failed],
        "give_up": list(failure.give_up),
        "inverse": failure.inverse,
        "notes": list(failure.notes),
    }


def _rows(m: NDArray[np.floating]) -> list[list[float]]:
    return [[float(x) for x in row] for row in m]


def _finite_or_none(x: float) -> float | None:
    return x if math.isfinite(x) else None


def _indent(text: str) -> str:
    return "\n".join("  " + line for line in text.splitlines())

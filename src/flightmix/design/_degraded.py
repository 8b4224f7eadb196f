"""The design ``flightmix design --failed I --give-up Qz --inverse max-authority`` makes.

:func:`redesigned` designs the airframe without its failed rotors
(:func:`flightmix.analysis.failed_airframe`), writes the chosen inverse
(:func:`flightmix.analysis._redesign`) into it and recomputes every figure of its report
for the matrix written: controllability, hover at the airframe's mass, torque authority at that
hover. The verdict is taken at the hover thrust: when the rotors left cannot hold the axes kept
with margin in every direction (hover ACAI <= 0) nothing is designed, and
:attr:`Degraded.refused` says why and which ``--give-up`` options would work.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from flightmix.analysis import GIVE_UP_CHOICES, failed_airframe, redesign, rotor_text
from flightmix.design._design import Design
from flightmix.design._hover import cannot_hover_warning
from flightmix.design._report import DesignReport, Failure
from flightmix.errors import AirframeError, AuthorityError
from flightmix.model import Airframe
from flightmix.params import ParamSet

__all__ = ["Degraded", "redesigned"]


@dataclass(frozen=True, eq=False)
class Degraded:
    """What ``flightmix design --failed/--give-up/--inverse`` makes (:func:`redesigned`).

    Attributes
    ----------
    design
        The design to write: the airframe without the failed rotors, the chosen inverse in its
        matrix, and its own controllability, hover at the airframe's mass and torque authority
        at that hover; ``None`` when :attr:`refused`.
    failed
        ``(label, output)`` of each failed rotor, e.g. ``("rotor0", 0)``.
    give_up, inverse
        The axes given up and the inverse, as asked.
    hover_fz
        The hover collective the verdict was taken at: ``-m g`` in N (physical), or the Fz
        command that holds the weight (normalised); ``None`` when refused before it was known.
    acai
        The hover ACAI of the axes kept (> 0: margin in every direction), when computed.
    notes
        Lines for the report (the verdict, the share of the attainable torques).
    loud
        What the user must not miss (for stderr): the reduced-attitude warning.
    data
        The redesign's figures, for JSON.
    refused
        Why nothing was made (the rotors left cannot control the axes kept at the hover thrust)
        and which ``--give-up`` options would work; ``None`` when :attr:`design` is made.
    """

    design: Design | None
    failed: tuple[tuple[str, int], ...]
    give_up: tuple[str, ...]
    inverse: str
    hover_fz: float | None = None
    acai: float | None = None
    notes: tuple[str, ...] = ()
    loud: tuple[str, ...] = ()
    data: dict[str, Any] = field(default_factory=dict)
    refused: str | None = None

    @property
    def report(self) -> DesignReport:
        """The degraded design's own report (its matrix, hover and authority).

        Raises
        ------
        AuthorityError
            Nothing was designed (:attr:`refused`).
        """
        if self.design is None:
            raise AuthorityError(self.refused or "nothing was designed")
        return DesignReport(
            self.design, failure=Failure(self.failed, self.give_up, self.inverse, self.notes)
        )


def redesigned(
    airframe: Airframe,
    *,
    failed: Sequence[int] = (),
    give_up: Sequence[str] = (),
    inverse: str = "pinv",
    normalised: bool = False,
    board: str = "varmint",
    bandwidth_hz: tuple[float | None, float | None] = (None, None),
) -> Degraded:
    """The design of ``airframe`` with the rotors on outputs ``failed`` stopped, the ``give_up``
    axes left uncontrolled and the ``inverse`` written (see the module docstring).

    The verdict is taken at the hover thrust of the airframe's mass (``Fz = -m g``, or the
    normalised command that holds it): the rotors left must hold ``Fz`` and the torques kept
    with margin in every direction (hover ACAI > 0). If they cannot, nothing is designed:
    :attr:`Degraded.refused` says why and which ``--give-up`` options would work.

    ``bandwidth_hz`` is the controller gains' target (:func:`flightmix.design.design_mixer`);
    the gains written are those of the pseudo-inverse of the rotors left.

    Raises
    ------
    AuthorityError
        Bad input: an output without a rotor, an unknown inverse or axis, ``max-authority``
        with ``--give-up``, or not a multirotor.
    """
    from flightmix.design._design import design_mixer

    if inverse not in ("pinv", "max-authority"):
        raise AuthorityError(f"--inverse: expected pinv or max-authority, got {inverse!r}")
    give_up = tuple(dict.fromkeys(give_up))
    if inverse == "max-authority" and give_up:
        raise AuthorityError("--inverse max-authority needs full control (no --give-up)")
    failed = tuple(sorted(set(failed)))
    af = failed_airframe(airframe, failed, give_up)
    labels = airframe.actuator_labels()
    lost = tuple((labels[i], r.output) for i, r in enumerate(airframe.rotors) if r.output in failed)
    kept = [a for a in ("Fz", "Qx", "Qy", "Qz") if a not in give_up]
    nothing = Degraded(None, lost, give_up, inverse)
    gone = ", ".join(rotor_text(*x) for x in lost)
    who = f"with {gone} failed, the {len(af.rotors)} rotors left" if lost else "the rotors"
    mass = f"the weight of {airframe.mass_kg:g} kg"
    try:
        base = design_mixer(af, normalised=normalised, board=board, bandwidth_hz=bandwidth_hz)
    except AirframeError:
        why = _why_not_designed(airframe, failed, give_up, normalised, board, who, kept)
        advice = _give_up_advice(airframe, failed, give_up, inverse, normalised, board)
        return replace(nothing, refused=f"not designed: {why}{advice}")
    if base.hover is None or not base.airframe.rotors:
        raise AuthorityError(
            "--failed, --give-up and --inverse redesign a multirotor's mixer (vertical thrust)"
        )
    fz = float(base.hover.command[2])
    redone = redesign(base.params, inverse=inverse, give_up=give_up, fz=fz)
    index = float(redone.data["acai"])
    at = _fz_text(fz, normalised)
    if index <= 0:
        why = (
            f"{who} cannot hold {', '.join(kept)} at the hover thrust ({at}, {mass}) with margin "
            f"in every direction (hover ACAI {index:.3g} <= 0): not controllable"
        )
        advice = _give_up_advice(airframe, failed, give_up, inverse, normalised, board)
        return replace(nothing, hover_fz=fz, acai=index, refused=f"not designed: {why}{advice}")
    design = _with_mixer(base, redone.params)
    notes = [
        f"controllable at the hover thrust ({at}, {mass}): hover ACAI {index:.3g} > 0 on "
        f"{', '.join(kept)}",
        *redone.notes,
    ]
    loud = list(redone.loud)
    data = {**redone.data, "failed": [o for _, o in lost], "hover_fz": fz}
    return Degraded(
        design, lost, give_up, inverse, fz, index, tuple(notes), tuple(loud), data, None
    )


def _why_not_designed(
    airframe: Airframe,
    failed: tuple[int, ...],
    give_up: tuple[str, ...],
    normalised: bool,
    board: str,
    who: str,
    kept: Sequence[str],
) -> str:
    """Why the design pipeline refused the rotors left (its pseudo-inverse of them couples the
    axes), said from the intact design's vehicle with the failed motors' bounds set to 0:
    ``who`` (the rotors left) cannot hold the ``kept`` axes at the hover thrust, or could, but
    not with that mixer."""
    from flightmix.design._design import design_mixer

    mass = f"the weight of {airframe.mass_kg:g} kg"
    intact = design_mixer(airframe, normalised=normalised, board=board)
    fz0 = None if intact.hover is None else float(intact.hover.command[2])
    try:
        trial = redesign(intact.params, failed=failed, give_up=give_up, fz=fz0)
    except AuthorityError:
        return f"{who} cannot control {', '.join(kept)} independently"
    index = float(trial.data["acai"])
    at = _fz_text(fz0 or 0.0, normalised)
    return (
        f"{who} cannot hold {', '.join(kept)} at the hover thrust ({at}, {mass}) with "
        f"margin in every direction (hover ACAI {index:.3g} <= 0): not controllable"
        if index <= 0
        else f"{who} could hold {', '.join(kept)} (hover ACAI {index:.3g}), but their "
        "pseudo-inverse couples the axes and flightmix cannot design that mixer"
    )


def _fz_text(fz: float, normalised: bool) -> str:
    """``Fz = -25.5 N`` or ``Fz = -0.39 (normalised)``."""
    return f"Fz = {fz:.4g} (normalised)" if normalised else f"Fz = {fz:.4g} N"


def _give_up_advice(
    airframe: Airframe,
    failed: Sequence[int],
    give_up: tuple[str, ...],
    inverse: str,
    normalised: bool,
    board: str,
) -> str:
    """``; --give-up Qz would work ...`` or ``; no --give-up option helps ...``: the
    ``--give-up`` options (added to those given) with which :func:`redesigned` makes a design."""
    left = [a for a in GIVE_UP_CHOICES if a not in give_up]
    if not left:
        return ""
    works = [
        a for a in left
        if redesigned(airframe, failed=failed, give_up=(*give_up, a), normalised=normalised,
                      board=board).refused is None
    ]  # fmt: skip
    if works:
        options = " ".join(f"--give-up {a}" for a in (*give_up, *works))
        also = " (with --inverse pinv)" if inverse != "pinv" else ""
        return f"; {options}{also} would work: it keeps thrust, roll and pitch and lets yaw spin"
    tried = ", ".join(f"--give-up {a}" for a in left)
    return f"; no --give-up option helps ({tried}: not controllable either)"


def _with_mixer(base: Design, params: ParamSet) -> Design:
    """``base`` (a design) with the Fz..Qz columns of its rotors taken from ``params`` (a
    redesign of its parameters), round-off removed, and every figure that depends on the
    matrix recomputed: controllability, the table and parameters, hover, torque authority."""
    from flightmix.design import _maths as maths
    from flightmix.design._authority import design_authority
    from flightmix.design._hover import hover_of  # the pipeline's own hover, for this matrix
    from flightmix.params import mixer_param

    af = base.airframe
    mixer = np.array(base.mixer, dtype=np.float64)
    for j, r in enumerate(af.rotors):
        for a in range(2, 6):
            mixer[j, a] = params.float_value(mixer_param("PRI", a, r.output))
    units, scale = base.units, base.full_scale
    m_norm = mixer if base.normalised else mixer * units[None, :] / scale[:, None]
    m_norm = maths.clean(m_norm)
    ctrl = maths.analyse(base.normalised_effectiveness, m_norm, base.effectiveness)
    m_norm = maths.clean(m_norm, ctrl.uncontrolled)
    if ctrl.controlled:  # on the axes kept: a given-up axis is disturbed, not commanded
        from flightmix.model import WRENCH_AXES

        k = [WRENCH_AXES.index(a) for a in ctrl.controlled]
        product = base.normalised_effectiveness[k] @ m_norm[:, k]
        error = float(np.abs(product - np.eye(len(k))).max())
        ctrl = replace(ctrl, identity_error=error)
    mixer = m_norm if base.normalised else scale[:, None] * m_norm / units[None, :]
    matrix = np.array(base.table.matrix, dtype=np.float64)
    values: dict[str, object] = {}
    for j, out in enumerate(af.outputs()):
        matrix[:6, out] = mixer[j]
    matrix32 = matrix.astype(np.float32)
    for out in af.outputs():
        for a in range(6):
            values[mixer_param("PRI", a, out)] = float(matrix32[a, out])
    table = replace(base.table, matrix=matrix32)
    new_params = base.params.updated(values)
    hover, hover_note = hover_of(af, ctrl, mixer, units, new_params, base.normalised)
    authority, authority_nm, authority_note = design_authority(
        af, new_params, hover, base.normalised
    )
    warnings = [w for w in base.warnings if ": cannot hover at " not in w]
    cannot = cannot_hover_warning(af, hover)
    if cannot is not None:
        warnings.append(cannot)
    return replace(
        base,
        mixer=mixer,
        controllability=ctrl,
        table=table,
        params=new_params,
        hover=hover,
        hover_note=hover_note,
        authority=authority,
        authority_nm=authority_nm,
        authority_note=authority_note,
        warnings=tuple(dict.fromkeys(warnings)),
    )

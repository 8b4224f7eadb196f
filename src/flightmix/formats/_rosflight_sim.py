"""rosflight_sim's multirotor dynamics parameters (a ROS 2 parameter file), read and written.

The simulator's multirotor model (its forces-and-moments and dynamics nodes, read from
``rosflight/rosflight_ros_pkgs`` ``rosflight_sim/`` at 68729f2; docs/formats.md): rotor i,
driven by PWM output i, sits at ``(d_i cos(theta_i), d_i sin(theta_i), 0)`` (``rotor_dists`` m,
``rotor_radial_angles`` degrees clockwise from the nose seen from above) and thrusts along
``-z``; its yaw torque is ``-dir_i Q_i``, so ``rotor_rotation_directions`` -1 is CCW seen from
above (+Qz) and +1 CW; ``C_T(J) = CT_0 + CT_1 J + CT_2 J^2`` (likewise C_Q) with the advance
ratio J; the motor is ``KQ`` (V s/rad, also the torque constant), ``R_motor``, ``I_0`` at
``V_max`` volts for a full command; ``rho``; ``mass`` (for ``standalone_dynamics``, in ``/**``)
and ``Jxx..Jzz`` in ``/standalone_dynamics``; body drag ``CD``, ``A_c``, induced drag
``CD_induced`` and the 5 ``ground_effect`` coefficients. Every double is written with a decimal
point (the ROS 2 parameter parser is strict about types).

What the simulator cannot represent: rotor height and any thrust direction other than -z,
rotors on outputs other than 0..n-1, control surfaces, per-rotor propellers and motors. The
airframe's ``inertia_kg_m2`` is ``Jxx..Jzz``, its propeller's ``ct_poly``/``cq_poly`` are
``CT_0..2``/``CQ_0..2``, its ``body_drag_area_m2`` is ``CD * A_c``, its
``induced_drag_s_per_m`` is ``CD_induced``, its ``ground_effect_n`` is ``ground_effect``, its
``gravity_m_s2`` is the dynamics node's ``gravity`` (9.81 when the file does not set it, the
node's default; written in ``/**``), and rosflight_sim's clamp of ``C_T``, ``C_Q`` <= 0 to 1e-4
is the airframe's ``propeller_coefficient_floor`` (1e-4 when read). An airframe without inertia
gets the placeholder documented in ``docs/formats.md``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from flightmix.errors import FormatError, located
from flightmix.formats._base import Read, Written, clean, fmt_float, lift_rotors
from flightmix.formats._yamlparams import Located, number, yaml_root
from flightmix.model import (
    DEFAULT_AIR_DENSITY,
    ROSFLIGHT_SIM_GRAVITY,
    Airframe,
    Motor,
    Propeller,
    Rotor,
)

__all__ = ["INERTIA_KEYS", "read", "write"]

#: Inertia parameters of ``/standalone_dynamics`` (kg m^2), tensor entries with a plus sign.
INERTIA_KEYS = ("Jxx", "Jxy", "Jxz", "Jyy", "Jyz", "Jzz")
#: Terms of the simulator that an airframe file does not hold (kept in ``Read.extras``).
EXTRA_KEYS = ("CT_1", "CT_2", "CQ_1", "CQ_2", "CD", "A_c", "CD_induced", "ground_effect")
#: rosflight_sim replaces a C_T(J) or C_Q(J) at or below 0 by this.
SIM_COEFFICIENT_FLOOR = 1e-4
_REQUIRED = (
    "num_rotors",
    "rotor_dists",
    "rotor_radial_angles",
    "rotor_rotation_directions",
    "CT_0",
    "CQ_0",
    "D_prop",
    "V_max",
    "R_motor",
    "I_0",
    "KQ",
)
#: rosflight_sim's shipped multirotor (reference section 4.4): 3.5 kg, Jxx = Jyy = 0.08,
#: Jzz = 0.12 kg m^2 with rotors 0.25 m from the centre. Scaled by m r^2 as a placeholder.
_SHIPPED_INERTIA = (0.08, 0.0, 0.0, 0.08, 0.0, 0.12)
_SHIPPED_MASS_KG = 3.5
_SHIPPED_ARM_M = 0.25
#: One row of the inertia tensor, kg m^2.
_Row = tuple[float, float, float]


def _params(text: str, source: str) -> dict[str, Located]:
    root = yaml_root(text, source)
    if root is None or not isinstance(root.value, dict):
        raise FormatError(
            located(
                source,
                None if root is None else root.line,
                "expected a ROS 2 parameter "
                "file: node names (e.g. /multirotor_forces_and_moments) with ros__parameters",
            )
        )
    merged: dict[str, Located] = {}
    blocks = sorted(root.value.items(), key=lambda kv: kv[0] != "/**")  # node blocks win
    for node, block in blocks:
        body = block.value
        if not isinstance(body, dict) or "ros__parameters" not in body:
            raise FormatError(
                located(source, block.line, f"{node}: expected a 'ros__parameters' mapping")
            )
        params = body["ros__parameters"]
        if not isinstance(params.value, dict):
            raise FormatError(
                located(source, params.line, f"{node}.ros__parameters: expected a mapping")
            )
        merged.update(params.value)
    return merged


def _list(params: Mapping[str, Located], key: str, n: int, source: str) -> list[Located]:
    item = params[key]
    if not isinstance(item.value, list):
        raise FormatError(located(source, item.line, f"{key}: expected a list, got {item.value!r}"))
    if len(item.value) < n:
        raise FormatError(
            located(source, item.line, f"{key}: {len(item.value)} entries but num_rotors is {n}")
        )
    return list(item.value[:n])


def _num(
    params: Mapping[str, Located],
    source: str,
    key: str,
    *,
    positive: bool = False,
    integer: bool = False,
) -> float:
    """Parameter ``key`` as a number (an integer, a positive one).

    Raises
    ------
    FormatError
        Not a number of that kind.
    """
    x = number(params[key], source, key, integer=integer)
    if positive and x <= 0:
        raise FormatError(
            located(source, params[key].line, f"{key}: expected a positive number, got {x:g}")
        )
    return x


def read(text: str, source: str, default_name: str) -> Read:
    """Read a rosflight_sim multirotor dynamics file.

    Raises
    ------
    FormatError
        Not a ROS 2 parameter file, a fixed-wing file, a required parameter missing, a wrong
        type or value; one line naming file, line and parameter.
    """
    params = _params(text, source)
    _check_multirotor(params, source)

    def num(key: str, *, positive: bool = False) -> float:
        return _num(params, source, key, positive=positive)

    rotors = _rotors(params, source)
    warnings: list[str] = []
    lost: list[str] = []
    if "rho" in params:
        rho = num("rho", positive=True)
    else:
        rho = DEFAULT_AIR_DENSITY
        warnings.append(f"{source}: rho: missing; {DEFAULT_AIR_DENSITY:g} kg/m^3 assumed")
    if "mass" in params:
        mass = num("mass", positive=True)
    else:
        mass = 1.0
        lost.append("mass: not in the file (rosflight_sim reads it from /**); 1.0 kg assumed")
    extras = _extras(params, source)
    polys: dict[str, tuple[float, float, float]] = {}
    for key, name in (("CT", "ct_poly"), ("CQ", "cq_poly")):
        if extras.get(f"{key}_1", 0.0) != 0.0 or extras.get(f"{key}_2", 0.0) != 0.0:
            polys[name] = (
                num(f"{key}_0"),
                extras.get(f"{key}_1", 0.0),
                extras.get(f"{key}_2", 0.0),
            )
    inertia_tensor = _inertia(extras, lost)
    drag_area = 0.0
    if "CD" in extras and "A_c" in extras:
        drag_area = float(extras["CD"]) * float(extras["A_c"])
    elif "CD" in extras or "A_c" in extras:
        lost.append("body drag: CD and A_c are needed together; the airframe gets no body drag")
    induced = float(extras.get("CD_induced", 0.0))
    if induced < 0.0:
        raise FormatError(
            located(
                source,
                params["CD_induced"].line,
                f"CD_induced: expected a number >= 0 (s/m), got {induced:g}",
            )
        )
    ground = extras.get("ground_effect")
    ground_effect = None if ground is None or not any(ground) else tuple(ground)
    gravity = num("gravity", positive=True) if "gravity" in params else ROSFLIGHT_SIM_GRAVITY
    if "rotor_positions" in params:
        warnings.append(
            f"{located(source, params['rotor_positions'].line, 'rotor_positions')}: ignored, as "
            "rosflight_sim ignores it (rotor_dists and rotor_radial_angles place the rotors)"
        )
    af = Airframe(
        name=default_name,
        rotors=tuple(rotors),
        propeller=Propeller(
            num("D_prop", positive=True), num("CT_0", positive=True), num("CQ_0"), **polys
        ),
        motor=Motor(num("R_motor"), num("KQ", positive=True), num("I_0")),
        battery_max_v=num("V_max", positive=True),
        air_density=rho,
        mass_kg=mass,
        inertia_kg_m2=inertia_tensor,
        body_drag_area_m2=drag_area,
        gravity_m_s2=gravity,
        induced_drag_s_per_m=induced,
        ground_effect_n=ground_effect,
        propeller_coefficient_floor=SIM_COEFFICIENT_FLOOR,
        source=source,
    )
    return Read(af, lost=tuple(lost), warnings=tuple(warnings), extras=extras)


def _check_multirotor(params: Mapping[str, Located], source: str) -> None:
    """Refuse a fixed-wing file and one without a required multirotor parameter.

    Raises
    ------
    FormatError
        Either.
    """
    if "wing_s" in params or "C_L_O" in params:
        raise FormatError(
            located(
                source,
                params.get("wing_s", params.get("C_L_O", Located(0, 0))).line or None,
                "fixed-wing dynamics: flightmix reads rosflight_sim's multirotor model only",
            )
        )
    for key in _REQUIRED:
        if key not in params:
            raise FormatError(
                located(source, None, f"{key}: missing (rosflight_sim multirotor parameter)")
            )


def _rotors(params: Mapping[str, Located], source: str) -> list[Rotor]:
    """The rotors: ``num_rotors`` of them, rotor i on output i, placed by ``rotor_dists`` and
    ``rotor_radial_angles``, spinning by ``rotor_rotation_directions``.

    Raises
    ------
    FormatError
        Not 1..10 rotors, a list too short, a direction other than -1 or 1.
    """
    n = int(_num(params, source, "num_rotors", integer=True))
    if not 1 <= n <= 10:
        raise FormatError(
            located(
                source,
                params["num_rotors"].line,
                f"num_rotors: expected 1..10 rotors (outputs 0..9), got {n}",
            )
        )
    dists = _list(params, "rotor_dists", n, source)
    angles = _list(params, "rotor_radial_angles", n, source)
    dirs = _list(params, "rotor_rotation_directions", n, source)
    rotors = []
    for i in range(n):
        d = number(dists[i], source, f"rotor_dists[{i}]")
        a = math.radians(number(angles[i], source, f"rotor_radial_angles[{i}]"))
        s = dirs[i].value
        if isinstance(s, bool) or s not in (-1, 1):
            raise FormatError(
                located(
                    source,
                    dirs[i].line,
                    f"rotor_rotation_directions[{i}]: expected -1 "
                    f"(CCW seen from above) or 1 (CW), got {s!r}",
                )
            )
        rotors.append(
            Rotor(
                (d * math.cos(a), d * math.sin(a), 0.0),
                (0.0, 0.0, -1.0),
                "CCW" if s == -1 else "CW",
                i,
            )
        )
    return rotors


def _extras(params: Mapping[str, Located], source: str) -> dict[str, Any]:
    """The simulator's terms an airframe file does not hold as such (:data:`EXTRA_KEYS`) and
    the inertia parameters given, as numbers.

    Raises
    ------
    FormatError
        A value that is not a number, a ground effect that is not 5 numbers.
    """
    extras: dict[str, Any] = {}
    for key in EXTRA_KEYS:
        if key not in params:
            continue
        if key == "ground_effect":
            ge = params[key]
            if not isinstance(ge.value, list) or len(ge.value) != 5:
                raise FormatError(located(source, ge.line, "ground_effect: expected 5 numbers"))
            extras[key] = [number(v, source, f"ground_effect[{k}]") for k, v in enumerate(ge.value)]
        else:
            extras[key] = _num(params, source, key)
    for key in INERTIA_KEYS:
        if key in params:
            extras[key] = _num(params, source, key)
    return extras


def _inertia(extras: Mapping[str, Any], lost: list[str]) -> tuple[_Row, _Row, _Row] | None:
    """The inertia tensor of ``Jxx..Jzz`` when all six are given (else ``None``; part of them
    is said in ``lost``)."""
    given = [k for k in INERTIA_KEYS if k in extras]
    if len(given) == len(INERTIA_KEYS):
        j = {k: float(extras[k]) for k in INERTIA_KEYS}
        return (
            (j["Jxx"], j["Jxy"], j["Jxz"]),
            (j["Jxy"], j["Jyy"], j["Jyz"]),
            (j["Jxz"], j["Jyz"], j["Jzz"]),
        )
    if given:
        lost.append(
            f"inertia {', '.join(given)}: only part of the tensor is given (rosflight_sim takes "
            "its defaults for the rest); the airframe gets no inertia"
        )
    return None


def write(airframe: Airframe, extras: Mapping[str, Any]) -> Written:
    """Write ``airframe`` as a rosflight_sim multirotor dynamics file.

    The airframe's simulation fields give the advance-ratio terms, inertia, body and induced
    drag, ground effect and gravity (``extras`` from reading a rosflight_sim file supplies the
    split of ``C_D A`` into ``CD`` and ``A_c``); an airframe without inertia gets a placeholder
    scaled from the simulator's shipped vehicle, said in ``warnings``, and one whose
    coefficients the simulator would clamp differently is said in ``lost``.

    Raises
    ------
    FormatError
        No upright rotor, or the upright rotors are not on outputs 0..n-1.
    """
    lost: list[str] = []
    warnings: list[str] = []
    lift = _sim_rotors(airframe, lost)
    ex = _written_extras(airframe, extras, lift, lost, warnings)
    return Written(_file_text(airframe, lift, ex), lost=tuple(lost), warnings=tuple(warnings))


def _sim_rotors(airframe: Airframe, lost: list[str]) -> list[Rotor]:
    """The upright rotors, by output (which must be 0..n-1); what the simulator cannot take is
    said in ``lost``.

    Raises
    ------
    FormatError
        No upright rotor, or the upright rotors are not on outputs 0..n-1.
    """
    lift, _ = lift_rotors(airframe, lost, "the simulator")
    if not lift:
        raise FormatError(
            f"{airframe.name}: rotors: rosflight_sim's multirotor model needs upright rotors, "
            "and the airframe has none"
        )
    lift = sorted(lift, key=lambda r: r.output)
    outputs = [r.output for r in lift]
    if outputs != list(range(len(lift))):
        raise FormatError(
            f"{airframe.name}: rotors[*].output: rosflight_sim drives rotor i from PWM output i, "
            f"but the rotors are on outputs {outputs}; put them on outputs 0..{len(lift) - 1}"
        )
    if any(r.position_m[2] != 0.0 for r in lift):
        lost.append("rotor heights (z): the simulator puts every rotor at z = 0")
    if airframe.surfaces:
        lost.append(
            f"surfaces ({', '.join(s.name for s in airframe.surfaces)}): not in the "
            "multirotor model"
        )
    if any(r.propeller is not None or r.motor is not None for r in lift):
        lost.append("per-rotor propellers and motors: the simulator has one of each")
    lost.append("output PWM rates and rotor names: not in the simulator's parameters")
    return lift


def _written_extras(
    airframe: Airframe,
    extras: Mapping[str, Any],
    lift: list[Rotor],
    lost: list[str],
    warnings: list[str],
) -> dict[str, Any]:
    """The simulator's terms to write (``extras`` read from a rosflight_sim file, updated from
    the airframe's simulation fields): advance-ratio terms, inertia (a placeholder, said in
    ``warnings``, when the airframe has none), body and induced drag, ground effect."""
    p = airframe.propeller
    ex = dict(extras)
    for key, poly in (("CT", p.ct_poly), ("CQ", p.cq_poly)):
        if poly is not None:
            ex[f"{key}_1"], ex[f"{key}_2"] = float(poly[1]), float(poly[2])
        ex.setdefault(f"{key}_1", 0.0)
        ex.setdefault(f"{key}_2", 0.0)
    if airframe.inertia_kg_m2 is not None:
        j = airframe.inertia_kg_m2
        ex.update(Jxx=j[0][0], Jxy=j[0][1], Jxz=j[0][2], Jyy=j[1][1], Jyz=j[1][2], Jzz=j[2][2])
    if airframe.body_drag_area_m2 > 0.0 or "CD" not in ex or "A_c" not in ex:
        cd_a = float(ex.get("CD", 0.0)) * float(ex.get("A_c", 0.0))
        if not math.isclose(cd_a, airframe.body_drag_area_m2, rel_tol=1e-9, abs_tol=1e-15):
            # The airframe's C_D A as a unit coefficient on that area.
            ex["CD"], ex["A_c"] = 1.0, airframe.body_drag_area_m2
    ex.setdefault("CD", 0.0)
    ex.setdefault("A_c", 0.0)
    arm = max(math.hypot(r.position_m[0], r.position_m[1]) for r in lift)
    if not all(k in ex for k in INERTIA_KEYS):
        scale = (airframe.mass_kg / _SHIPPED_MASS_KG) * (arm / _SHIPPED_ARM_M) ** 2
        for k, v in zip(INERTIA_KEYS, _SHIPPED_INERTIA, strict=True):
            ex.setdefault(k, v * scale)
        warnings.append(
            "inertia: the airframe has none; wrote a placeholder, rosflight_sim's shipped "
            f"multirotor inertia scaled by m r^2 (Jxx = Jyy = {ex['Jxx']:.4g}, Jzz = "
            f"{ex['Jzz']:.4g} kg m^2): measure yours"
        )
    ex["CD_induced"] = float(airframe.induced_drag_s_per_m)
    ex["ground_effect"] = [float(g) for g in (airframe.ground_effect_n or (0.0,) * 5)]
    has_poly = p.ct_poly is not None or p.cq_poly is not None
    if has_poly and airframe.propeller_coefficient_floor != SIM_COEFFICIENT_FLOOR:
        floor = airframe.propeller_coefficient_floor
        lost.append(
            "propeller_coefficient_floor: rosflight_sim replaces a C_T(J) or C_Q(J) <= 0 by "
            f"{SIM_COEFFICIENT_FLOOR:g}, the airframe "
            + (f"by {floor:g}" if floor > 0.0 else "extrapolates the polynomials")
        )
    return ex


def _file_text(airframe: Airframe, lift: list[Rotor], ex: Mapping[str, Any]) -> str:
    """The parameter file: ``/**`` (mass, gravity), the forces-and-moments node's rotors,
    propeller, motor and drag terms, the standalone dynamics' inertia."""
    p, m = airframe.propeller, airframe.motor

    def flist(values: list[float]) -> str:
        return "[" + ", ".join(fmt_float(v) for v in values) + "]"

    # rounded as the airframe model rounds positions from an arm and an angle: 0.275, not
    # 0.27500000000024194; 30.0 degrees, not 29.999999999970903
    dists = [clean(math.hypot(r.position_m[0], r.position_m[1])) for r in lift]
    angles = [
        clean(math.degrees(math.atan2(r.position_m[1], r.position_m[0])) % 360.0) % 360.0
        for r in lift
    ]
    lines = [
        f"# rosflight_sim multirotor dynamics, written by flightmix convert ({airframe.name}).",
        "# rotor i is driven by PWM output i; rotor_rotation_directions -1 = CCW seen from above.",
        "/**:",
        "  ros__parameters:",
        f"    mass: {fmt_float(airframe.mass_kg)}",
        f"    gravity: {fmt_float(airframe.gravity_m_s2)}",
        "/multirotor_forces_and_moments:",
        "  ros__parameters:",
        f"    rho: {fmt_float(airframe.air_density)}",
        f"    num_rotors: {len(lift)}",
        f"    rotor_dists: {flist(dists)}",
        f"    rotor_radial_angles: {flist(angles)}",
        "    rotor_rotation_directions: ["
        + ", ".join("-1" if r.spin == "CCW" else "1" for r in lift)
        + "]",
        f"    CT_0: {fmt_float(p.ct)}",
        f"    CT_1: {fmt_float(ex['CT_1'])}",
        f"    CT_2: {fmt_float(ex['CT_2'])}",
        f"    CQ_0: {fmt_float(p.cq)}",
        f"    CQ_1: {fmt_float(ex['CQ_1'])}",
        f"    CQ_2: {fmt_float(ex['CQ_2'])}",
        f"    D_prop: {fmt_float(p.diameter_m)}",
        f"    V_max: {fmt_float(airframe.battery_max_v)}",
        f"    R_motor: {fmt_float(m.resistance_ohm)}",
        f"    I_0: {fmt_float(m.no_load_current_a)}",
        f"    KQ: {fmt_float(m.kv_v_s_per_rad)}",
        f"    CD: {fmt_float(ex['CD'])}",
        f"    A_c: {fmt_float(ex['A_c'])}",
        f"    CD_induced: {fmt_float(ex['CD_induced'])}",
        f"    ground_effect: {flist(list(ex['ground_effect']))}",
        "/standalone_dynamics:",
        "  ros__parameters:",
        *[f"    {k}: {fmt_float(ex[k])}" for k in INERTIA_KEYS],
    ]
    return "\n".join(lines) + "\n"

"""How much of a multirotor's attainable set each allocation strategy uses, its torque
authority, and hover after a motor failure.

:func:`vehicle_of_source` turns what ``flightmix plot`` / ``authority`` names (a canned mixer,
a parameter file, an airframe file; resolved by :func:`flightmix.resolve.load_source`)
into the :class:`~flightmix.model.Vehicle` of a multirotor (its motor columns, their
real bounds); :func:`analyse` takes it with the firmware mixer it flies with and computes, at one
collective command ``Fz``:

- the torque authority: what the vehicle's firmware mixer delivers exactly about each axis
  (:func:`flightmix.analysis._authority`, the one authority computation; its
  definition is that function's :class:`~flightmix.analysis.Authority`), the figure
  ``design`` and ``plot --authority`` report for the same vehicle at the same thrust;
- the attainable torque set at that thrust (exact polytope: volume, axis limits);
- for each strategy, the *fraction* of that set it delivers exactly (the thrust and all three
  torques produced as commanded, within :data:`DELIVERY_RTOL` of each row's span). For the
  firmware mixer, when its matrix is a right inverse of the (surviving) effectiveness, the
  region it delivers exactly is the polytope ``{q : lower <= M (Fz, q) <= upper}`` and the
  fraction is a ratio of exact volumes; otherwise (and for the other strategies) it is
  measured on :data:`SAMPLES` points drawn uniformly from the attainable set (seeded: the same
  figures every run; standard error about ``sqrt(f (1 - f) / SAMPLES)``, 0.0065 at most);
- hover: rank, lost axes, whether the hover wrench is attainable and whether it is
  controllable (ACAI > 0, :func:`flightmix.analysis._attainable.acai`).

After a failure (``failed`` outputs produce nothing) the firmware, ArduPilot and Betaflight
strategies keep the matrix of the intact vehicle (none of them reconfigures); PX4
(``CA_FAILURE_MODE = 1``: the failed motor removed from the effectiveness) and ``optimal`` are
told (:func:`allocator_for`; ``flightmix sim --allocator`` follows the same convention).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.alloc import STRATEGY_NAMES, Allocator, FirmwareAllocator, strategy
from flightmix.analysis._attainable import (
    Halfspaces,
    linear_region,
    polytope_vertices,
    polytope_volume,
    ray_limit,
    sample_polytope,
    torque_slice,
    zonotope_halfspaces,
)
from flightmix.analysis._authority import Authority, authority, vehicle_of_mixer
from flightmix.analysis._hover import ROWS, Hover, hover_verdict
from flightmix.analysis._source import VehicleSource
from flightmix.errors import AuthorityError
from flightmix.firmware import Mixer
from flightmix.model import DEFAULT_AIR_DENSITY, GRAVITY, Vehicle, rank, thrust_torque_rows
from flightmix.params import ParamSet

Array = NDArray[np.float64]
#: Points drawn from the attainable torque set to measure a strategy's fraction.
SAMPLES = 6000
#: A wrench row is delivered when within this fraction of its span (float32 firmware: ~1e-7).
DELIVERY_RTOL = 1e-5
#: The strategies told which motors failed (the others keep the intact vehicle's mix).
TOLD_OF_FAILURES: frozenset[str] = frozenset({"px4", "optimal"})


def vehicle_of_source(src: VehicleSource) -> Vehicle:
    """The vehicle of a resolved source (:func:`flightmix.resolve.load_source`) as the
    authority analysis takes it: a multirotor, its motors idling where its mixer idles them
    (:func:`multirotor`), its mass when the source is an airframe it hovers.

    Raises
    ------
    AuthorityError
        No mixer or vehicle, or no motor that lifts (not a multirotor).
    """
    if src.mixer is None or src.vehicle is None:
        raise AuthorityError(f"{src.name}: {src.mixer_error or 'no mixer to analyse'}")
    mass = src.vehicle.mass_kg if src.kind == "airframe" and src.hover else None
    vehicle = replace(src.vehicle, name=src.name, mass_kg=mass, rho=src.rho,
                      battery_v=src.battery_v)  # fmt: skip
    return multirotor(vehicle, src.mixer)


def multirotor(vehicle: Vehicle, mixer: Mixer) -> Vehicle:
    """``vehicle`` checked to be a multirotor (every motor lifting), with the idle throttle of
    ``mixer`` (MOTOR_IDLE_THR when armed motors spin, ARM_SPIN_MOTORS = 1; else 0): the lower
    end of the motors' range (:meth:`~flightmix.model._vehicle.Vehicle.motor_bounds`).

    Raises
    ------
    AuthorityError
        No motor, or a motor that does not push upwards.
    """
    b = vehicle.motor_effectiveness
    if not vehicle.motors or np.any(b[2] >= 0):
        raise AuthorityError(
            f"{vehicle.name}: the authority analysis is for multirotors (every motor lifting); "
            "this one has motors that do not push upwards"
        )
    p = mixer.params
    idle = p.float_value("MOTOR_IDLE_THR") if p.int_value("ARM_SPIN_MOTORS") else 0.0
    return replace(vehicle, idle_throttle=min(max(idle, 0.0), 1.0))


def vehicle_of_params(
    params: ParamSet,
    name: str = "parameters",
    *,
    rho: float | None = None,
    battery_v: float | None = None,
) -> Vehicle:
    """The multirotor of a parameter set (its primary mixer and the vehicle it was made for),
    as :func:`vehicle_of_source` gives it for a parameter file.

    ``rho`` (kg/m^3, default the standard 1.225) and ``battery_v`` (V, default BATT_VOLT_MAX)
    are the air density and battery voltage of the motor model of a ``USE_MOTOR_PARAM = 1``
    mixer (the bounds in rotor speed squared are those of raw ``[idle, 1]`` at that voltage)."""
    return multirotor_of_mixer(Mixer(params), name, rho=rho, battery_v=battery_v)


def multirotor_of_mixer(
    mixer: Mixer,
    name: str = "parameters",
    *,
    rho: float | None = None,
    battery_v: float | None = None,
) -> Vehicle:
    """The multirotor a firmware-equivalent mixer already built from a parameter set flies
    (:func:`vehicle_of_params` without building the mixer again).

    Raises
    ------
    AuthorityError
        No vehicle for the mixer, or not a multirotor (one line starting with ``name``).
    """
    air = DEFAULT_AIR_DENSITY if rho is None else rho
    try:
        vehicle = vehicle_of_mixer(mixer, name=name, rho=air, battery_v=battery_v)
    except AuthorityError as exc:
        raise AuthorityError(f"{name}: {exc}") from None
    return multirotor(vehicle, mixer)


@dataclass(frozen=True, eq=False)
class AllocationStudy:
    """The analysis of one vehicle at one collective (see :func:`analyse`).

    ``authority`` is the vehicle's torque authority (the one result type of
    :mod:`flightmix.analysis._authority`: what its firmware mixer delivers exactly about each
    axis at this thrust); ``axis_limits`` and ``volume`` describe the attainable set (what the
    best allocation could reach with the same motors), which is larger for any vehicle with
    more motors than controlled axes.
    """

    vehicle: Vehicle
    failed: tuple[int, ...]
    fz: float
    rank: int
    volume: float
    axis_limits: Array
    hover: Hover
    fractions: dict[str, float]
    warnings: tuple[str, ...]
    slice_vertices: Array = field(default_factory=lambda: np.zeros((0, 3)))
    delivered_points: dict[str, Array] = field(default_factory=dict)
    #: Per strategy, (3, K, 2): how far it delivers exactly along K directions in each of the
    #: planes (Qx, Qy), (Qx, Qz), (Qy, Qz) (bisection); "attainable": the exact ray limits.
    sections: dict[str, Array] = field(default_factory=dict)
    authority: Authority | None = None

    def thrust_fraction(self) -> float:
        """``fz`` as a fraction of the full collective of the intact vehicle."""
        full = self.vehicle.max_fz
        return self.fz / full if full else 0.0

    def to_dict(self) -> dict[str, Any]:
        """The stable JSON form (see ``flightmix authority --json``)."""
        out: dict[str, Any] = {"target": self.vehicle.name, "failed": list(self.failed),
                               "rank": self.rank}  # fmt: skip
        if self.vehicle.force_units == "N":
            out["thrust_n"] = -self.fz
        else:
            out["thrust_fraction"] = self.thrust_fraction()
        out["units"] = self.vehicle.force_units
        out["hover"] = {
            "feasible": self.hover.feasible,
            "controllable": self.hover.controllable,
            "acai": self.hover.acai,
            "lost": list(self.hover.lost),
            "verdict": self.hover.verdict(),
        }
        if self.authority is not None:
            a = self.authority
            out["authority"] = {
                "feasible": a.feasible,
                "axis_limits": {
                    name: [-float(a.axis_limits[k, 0]), float(a.axis_limits[k, 1])]
                    for k, name in enumerate(ROWS[1:])
                },
            }
        out["attainable"] = {
            "volume": self.volume,
            "axis_limits": {
                name: [-float(self.axis_limits[k, 0]), float(self.axis_limits[k, 1])]
                for k, name in enumerate(ROWS[1:])
            },
        }
        out["strategies"] = {k: {"fraction": v} for k, v in self.fractions.items()}
        out["warnings"] = list(self.warnings)
        return out

    def text(self, rotor_names: Mapping[int, str] | None = None) -> str:
        """The human report; rotors named as everywhere, ``rotor0 (out 0)``, by
        ``rotor_names`` (board output -> the airframe's name) where given, else ``rotor{i}``
        with ``i`` the rotor's index in output order."""
        v = self.vehicle
        given = rotor_names or {}
        order = sorted({*v.motor_columns, *self.failed})

        def rotor(output: int) -> str:
            return f"{given.get(output) or f'rotor{order.index(output)}'} (out {output})"

        tu = "N m" if v.force_units == "N" else "normalised"
        fz = self.fz + 0.0  # never "-0"
        if v.force_units == "N":
            thrust = f"{-fz + 0.0:.4g} N (Fz = {fz:.4g} N)"
        else:
            thrust = f"{self.thrust_fraction():.3g} of full (Fz = {fz:.4g}, normalised)"
        limit_unit = " N m" if v.force_units == "N" else ""
        volume_unit = " (N m)^3" if v.force_units == "N" else ""
        lines = [
            f"{v.name}: authority at thrust {thrust}",
            f"  motors: {', '.join(rotor(c) for c in v.motor_columns)}"
            + (f"; failed: {', '.join(rotor(f) for f in self.failed)}" if self.failed else ""),
            f"  rank of (Fz, Qx, Qy, Qz) rows: {self.rank} of 4",
        ]
        if self.authority is not None:
            lines.append(f"  torque authority: what the firmware mixer delivers exactly ({tu}):")
            lines += _limit_lines(self.authority.axis_limits, limit_unit)
        lines.append(
            f"  attainable torque set at this thrust ({tu}): volume {self.volume:.4g}{volume_unit}"
            + (" (the best allocation's reach)" if self.authority is not None else "")
        )
        lines += _limit_lines(self.axis_limits, limit_unit)
        lines.append("  fraction of it delivered exactly (thrust and torques as commanded):")
        for name, f in self.fractions.items():
            bar = "#" * round(20 * f)
            lines.append(f"    {name:10s} {100 * f:5.1f} %  {bar}")
        lines.append(f"  hover: {self.hover.verdict()}")
        for w in self.warnings:
            lines.append(f"  warning: {w}")
        return "\n".join(lines)


def _limit_lines(limits: Array, unit: str) -> list[str]:
    """``    roll Qx   -2.293 .. +2.293 N m`` lines of axis limits (3, 2)."""
    lines = []
    for k, name in enumerate(("roll Qx", "pitch Qy", "yaw Qz")):
        lo, hi = limits[k]
        shown = [f"{sign}{abs(x):.4g}" if abs(x) > 0 else "0" for sign, x in (("-", lo), ("+", hi))]
        lines.append(f"    {name:9s} {shown[0]} .. {shown[1]}{unit}")
    return lines


def _tolerance(w4: Array, lo: Array, hi: Array) -> Array:
    span = np.abs(w4) @ (hi - lo)
    return DELIVERY_RTOL * np.where(span > 0, span, 1.0)


def delivered_exactly(wanted4: Array, got4: Array, tol: Array) -> NDArray[np.bool_]:
    """Rows (N,) where every one of Fz, Qx, Qy, Qz is within ``tol`` (4,)."""
    out: NDArray[np.bool_] = np.all(np.abs(got4 - wanted4) <= tol, axis=1)
    return out


def _firmware_matrix(vehicle: Vehicle, mixer: Mixer) -> Array:
    """The firmware's primary rows Fz..Qz for the vehicle's motor columns, (n, 4)."""
    m = np.asarray(mixer.applied_matrix(0x3), dtype=np.float64)
    return m[2:6, list(vehicle.motor_columns)].T


def analyse(
    vehicle: Vehicle,
    mixer: Mixer,
    fz: float,
    *,
    failed: Sequence[int] = (),
    strategies: Sequence[str] = STRATEGY_NAMES,
    samples: int = SAMPLES,
    keep_points: int = 0,
) -> AllocationStudy:
    """Authority of ``vehicle`` at collective ``fz`` with the ``failed`` outputs stopped.

    Parameters
    ----------
    vehicle
        From :func:`vehicle_of_source` (a multirotor).
    mixer
        The firmware-equivalent mixer it flies with.
    fz
        The collective command (mixer units: normalised, or N; negative upwards).
    failed
        Board outputs that produce nothing.
    strategies
        Names from :data:`flightmix.alloc.STRATEGY_NAMES`.
    samples
        Points used to measure the sampled fractions.
    keep_points
        Keep this many of the sampled torques each strategy delivers exactly (for plots).

    Raises
    ------
    AuthorityError
        A failed output that is not one of the vehicle's motors, or every motor failed.
    """
    dead = _dead_motors(vehicle, failed)
    b_true = vehicle.motor_effectiveness.copy()
    b_true[:, dead] = 0.0
    w_true = thrust_torque_rows(b_true)
    lo, hi = vehicle.motor_bounds()
    lo_t = np.where(dead, 0.0, lo)
    hi_t = np.where(dead, 0.0, hi)
    w_live, lo_live, hi_live = w_true[:, ~dead], lo[~dead], hi[~dead]
    warnings: list[str] = []
    r = rank(w_live)
    h4 = zonotope_halfspaces(w_live, lo_live, hi_live)
    sl = torque_slice(h4, fz) if h4.a.shape[0] else None
    volume = sl.volume if sl is not None else 0.0
    limits = sl.axis_limits if sl is not None else np.zeros((3, 2))
    hover = hover_verdict(w_live, lo_live, hi_live, h4, limits, fz)
    fw_authority = firmware_authority(vehicle, mixer, fz, failed=failed)

    fractions: dict[str, float] = {}
    points: dict[str, Array] = {}
    if sl is None or volume <= 0.0:
        warnings.append("no torque is attainable at this thrust: every fraction is 0")
        for name in strategies:
            fractions[name] = 0.0
        return AllocationStudy(vehicle, tuple(failed), fz, r, 0.0, limits, hover, fractions,
                               tuple(warnings), authority=fw_authority)  # fmt: skip
    pts = sample_polytope(sl.halfspaces, sl.vertices, samples, seed=20150901)
    sections: dict[str, Array] = {}
    reach = _plane_reach(sl.halfspaces) if keep_points else np.zeros((3, 0))
    if keep_points:
        sections["attainable"] = _plane_points(reach)
    wanted = np.hstack([np.full((pts.shape[0], 1), fz), pts])
    tol = _tolerance(w_true, lo_t, hi_t)
    for name in strategies:
        alloc = allocator_for(name, vehicle, mixer, dead)
        out = alloc.allocate_batch(wanted)
        got = out.commands @ w_true.T
        ok = delivered_exactly(wanted, got, tol)
        frac = float(ok.mean())
        if name == "firmware":
            exact = _firmware_exact_fraction(vehicle, mixer, w_true, fz, volume)
            if exact is not None:
                frac = exact
        fractions[name] = min(max(frac, 0.0), 1.0)
        if keep_points:
            points[name] = pts[ok][:keep_points]
            sections[name] = _sections(alloc, w_true, fz, tol, reach)
    if dead.any():
        warnings.append(
            "firmware, ardupilot and betaflight keep the intact vehicle's mix (they do not "
            "reconfigure after a failure); px4 and optimal are told which motors failed"
        )
    return AllocationStudy(vehicle, tuple(failed), fz, r, volume, limits, hover, fractions,
                           tuple(warnings), sl.vertices, points, sections,
                           fw_authority)  # fmt: skip


def _dead_motors(vehicle: Vehicle, failed: Sequence[int]) -> NDArray[np.bool_]:
    """Which of ``vehicle``'s motors (in its column order) are on the ``failed`` outputs.

    Raises
    ------
    AuthorityError
        A failed output that is not one of the vehicle's motors, or every motor failed.
    """
    cols = list(vehicle.motor_columns)
    for f in failed:
        if f not in cols:
            raise AuthorityError(
                f"--failed {f}: not a motor output of {vehicle.name} "
                f"(motors on {', '.join(str(c) for c in cols)})"
            )
    dead = np.array([c in failed for c in cols], dtype=bool)
    if dead.all():
        raise AuthorityError("every motor failed: nothing to analyse")
    return dead


def firmware_authority(
    vehicle: Vehicle, mixer: Mixer, fz: float, *, failed: Sequence[int] = ()
) -> Authority:
    """The torque authority of ``vehicle`` at collective ``fz`` with the ``failed`` outputs
    stopped: :func:`flightmix.analysis._authority` of its firmware ``mixer`` (which
    keeps the intact vehicle's mix) acting on the vehicle."""
    acting = vehicle.with_failed(list(failed)) if failed else vehicle
    return authority(mixer, acting, hover=fz, hover_note=f"Fz = {fz:.4g}", directions=4)


def allocator_for(name: str, vehicle: Vehicle, mixer: Mixer, dead: NDArray[np.bool_]) -> Allocator:
    """The strategy ``name`` for ``vehicle`` with the motors ``dead`` (n,) stopped, under this
    module's convention (module docstring): ``firmware`` is the vehicle's own mixer, and only
    ``px4`` and ``optimal`` are told of the failure (the dead columns removed, their bounds
    ``[0, 0]``); the others get the intact vehicle whatever ``dead`` says.

    Raises
    ------
    AllocationError
        An unknown strategy name.
    """
    b = vehicle.motor_effectiveness
    lower, upper = vehicle.motor_bounds()
    if name == "firmware":
        model = vehicle.motor_model
        to_actuator = None if model is None else model.omega_squared
        return FirmwareAllocator.from_mixer(
            mixer, b, lower, upper, vehicle.motor_columns, to_actuator
        )
    if name in TOLD_OF_FAILURES and dead.any():
        lo = np.where(dead, 0.0, lower)
        hi = np.where(dead, 0.0, upper)
        bt = b.copy()
        bt[:, dead] = 0.0
        return strategy(name, bt, lo, hi)
    return strategy(name, b, lower, upper)


def _firmware_exact_fraction(
    vehicle: Vehicle, mixer: Mixer, w_true: Array, fz: float, volume: float
) -> float | None:
    """Exact volume ratio of the firmware's linear region, when its matrix inverts the
    surviving effectiveness and the yaw cut does not apply."""
    m = _firmware_matrix(vehicle, mixer)
    if not np.allclose(w_true @ m, np.eye(4), atol=1e-5, rtol=0.0):
        return None
    idle = mixer.params.float_value("MOTOR_IDLE_THR")
    if abs(fz) < idle:
        return None
    lower, upper = vehicle.motor_bounds()
    region = linear_region(m, lower, upper, fz)
    verts = polytope_vertices(region)
    if verts.shape[0] == 0:
        return 0.0
    inner = polytope_volume(verts)
    return inner / volume if volume > 0 else None


def collective_for(
    vehicle: Vehicle,
    *,
    thrust_fraction: float | None = None,
    thrust_n: float | None = None,
    mass_kg: float | None = None,
) -> float:
    """The Fz command for one of the ways of naming a thrust (default: the airframe's weight
    for a physical vehicle with a mass, else half the full collective).

    Raises
    ------
    AuthorityError
        A thrust in newtons for a normalised mixer, or a value that is not a finite number.
    """
    given = [x for x in (thrust_fraction, thrust_n, mass_kg) if x is not None]
    for x in given:
        if not math.isfinite(x) or x < 0:
            raise AuthorityError(f"thrust: expected a finite number >= 0, got {x!r}")
    if thrust_fraction is not None:
        return thrust_fraction * vehicle.max_fz
    if thrust_n is not None or mass_kg is not None:
        if vehicle.force_units != "N":
            raise AuthorityError(
                f"{vehicle.name} is a normalised mixer (throttle units): give --thrust-fraction, "
                "not newtons or a mass"
            )
        return -(thrust_n if thrust_n is not None else (mass_kg or 0.0) * GRAVITY)
    if vehicle.force_units == "N" and vehicle.mass_kg:
        return -vehicle.mass_kg * GRAVITY
    return 0.5 * vehicle.max_fz


#: The planes of the sections: (first, second) torque axis, 0 Qx, 1 Qy, 2 Qz.
PLANES: tuple[tuple[int, int], ...] = ((0, 1), (0, 2), (1, 2))
#: Directions per plane in the sections.
SECTION_DIRECTIONS = 72


def _plane_dirs() -> Array:
    ang = np.linspace(0.0, 2 * np.pi, SECTION_DIRECTIONS, endpoint=False)
    d = np.zeros((len(PLANES), SECTION_DIRECTIONS, 3))
    for p, (i, j) in enumerate(PLANES):
        d[p, :, i] = np.cos(ang)
        d[p, :, j] = np.sin(ang)
    return d


def _plane_reach(section: Halfspaces) -> Array:
    """Exact ray limits (3, K) of the attainable torque section from zero torque."""
    d = _plane_dirs()
    out = np.zeros(d.shape[:2])
    for p in range(d.shape[0]):
        for k in range(d.shape[1]):
            lim = ray_limit(section, np.zeros(3), d[p, k])
            out[p, k] = lim if np.isfinite(lim) else 0.0
    return out


def _plane_points(reach: Array) -> Array:
    d = _plane_dirs()
    pts = d * reach[:, :, None]
    out = np.zeros((len(PLANES), d.shape[1], 2))
    for p, (i, j) in enumerate(PLANES):
        out[p] = pts[p][:, [i, j]]
    return out


def _sections(alloc: Allocator, w_true: Array, fz: float, tol: Array, reach: Array) -> Array:
    """How far ``alloc`` delivers exactly along each section direction (bisection between 0
    and the attainable limit: the first failure bounds the region seen from zero torque)."""
    d = _plane_dirs().reshape(-1, 3)
    top = reach.reshape(-1)
    lo = np.zeros_like(top)
    hi = top.copy()

    def ok(s: Array) -> NDArray[np.bool_]:
        wanted = np.hstack([np.full((d.shape[0], 1), fz), d * s[:, None]])
        got = alloc.allocate_batch(wanted).commands @ w_true.T
        return delivered_exactly(wanted, got, tol)

    full = ok(top * (1 - 1e-9))
    lo = np.where(full, top, lo)
    for _ in range(25):
        mid = 0.5 * (lo + hi)
        good = ok(mid)
        lo = np.where(good | full, np.where(full, top, mid), lo)
        hi = np.where(good | full, hi, mid)
    return _plane_points(lo.reshape(reach.shape))

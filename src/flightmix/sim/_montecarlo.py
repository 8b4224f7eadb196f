"""Monte-Carlo: fly N variants of one scenario and count how many fly.

Each variant draws (from one seeded generator, so a run is reproducible) a mass and an inertia
scale, a CG offset, a thrust scatter per rotor, gyro noise and a steady horizontal wind
(:class:`Variation`). The flights run on every core with the standard library's
``concurrent.futures`` process pool (``engine="local"``), or are handed to Dask
(``engine="dask"``, the optional extra ``flightmix[dask]``): ``dask.compute`` runs them on the
active ``dask.distributed`` client when there is one (a cluster), else on Dask's local process
scheduler.
"""

from __future__ import annotations

import importlib
import multiprocessing
import os
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any

import numpy as np

from flightmix.design import Airframe
from flightmix.errors import SimError
from flightmix.model import Vehicle
from flightmix.params import ParamSet
from flightmix.sim._allocation import FIRMWARE, check_allocator_name
from flightmix.sim._loop import simulate
from flightmix.sim._result import SensorModel
from flightmix.sim._scenario import Scenario
from flightmix.sim._vehicle import sim_vehicle
from flightmix.sim._verdict import Criterion


@dataclass(frozen=True)
class Variation:
    """Standard deviations of the random variations (normal draws).

    ``mass_rel`` and ``inertia_rel`` are relative (0.05 = 5 %), ``cg_m`` is per axis (m),
    ``thrust_rel`` per rotor (relative), ``gyro_noise_rad_s`` the gyro noise of every flight
    (not random), ``wind_m_s`` per horizontal axis.
    """

    mass_rel: float = 0.05
    inertia_rel: float = 0.10
    cg_m: float = 0.01
    thrust_rel: float = 0.03
    gyro_noise_rad_s: float = 0.0
    wind_m_s: float = 1.0


@dataclass(frozen=True)
class Outcome:
    """One variant's result: its index, the verdict (:data:`flightmix.sim._verdict.VERDICTS`),
    the reason, the crash time and every criterion measured."""

    index: int
    verdict: str
    reason: str | None
    crash_t_s: float | None
    criteria: tuple[Criterion, ...] = ()

    @property
    def flew(self) -> bool:
        """True when the verdict is ``flew``."""
        return self.verdict == "flew"


@dataclass(frozen=True)
class MonteCarloResult:
    """``n`` flights drawn with ``seed``, ``flown`` of them flew (``fraction``); one
    :class:`Outcome` each, in index order."""

    n: int
    flown: int
    outcomes: tuple[Outcome, ...]
    seed: int = 0

    @property
    def fraction(self) -> float:
        """The fraction that flew."""
        return self.flown / self.n if self.n else 0.0

    @property
    def failures(self) -> tuple[Outcome, ...]:
        """The outcomes that did not fly."""
        return tuple(o for o in self.outcomes if not o.flew)

    def worst(self) -> list[tuple[Criterion, int]]:
        """Per criterion name (in the order first seen), the worst value over the flights and
        the index of the flight that had it: a failed one first, else the one closest to its
        limit (the largest value of an upper limit, the smallest of a lower one)."""
        best: dict[str, tuple[Criterion, int]] = {}
        for o in self.outcomes:
            for c in o.criteria:
                old = best.get(c.name)
                if old is None or _worse(c, old[0]):
                    best[c.name] = (c, o.index)
        return list(best.values())


def _worse(a: Criterion, b: Criterion) -> bool:
    if a.passed != b.passed:
        return not a.passed
    if a.value is None or b.value is None:
        return a.value is None and b.value is not None
    return a.value < b.value if a.at_least else a.value > b.value


def variant_seed(seed: int, index: int) -> int:
    """The seed of flight ``index`` of a Monte-Carlo run with ``seed``: each variant is drawn
    from its own generator, so one flight can be flown again alone (``flightmix sim
    --monte-carlo N --seed S --variant I``)."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0])


def draw_variant(
    vehicle: Vehicle, variation: Variation, seed: int, index: int
) -> tuple[Vehicle, tuple[float, float, float], int]:
    """Variant ``index`` of a run with ``seed``: the varied vehicle, its steady wind (NED, m/s)
    and its gyro-noise seed."""
    s = variant_seed(seed, index)
    rng = np.random.default_rng(s)
    mass = max(0.2, 1.0 + variation.mass_rel * rng.standard_normal())
    inertia = max(0.2, 1.0 + variation.inertia_rel * rng.standard_normal())
    cg = variation.cg_m * rng.standard_normal(3)
    thrust = np.maximum(0.0, 1.0 + variation.thrust_rel * rng.standard_normal(vehicle.n_rotors))
    wind = variation.wind_m_s * rng.standard_normal(2)
    v = vehicle.varied(
        mass_scale=mass,
        inertia_scale=inertia,
        cg_offset_m=(float(cg[0]), float(cg[1]), float(cg[2])),
        thrust_scale=thrust,
    )
    return v, (float(wind[0]), float(wind[1]), 0.0), s


def draw_variants(
    vehicle: Vehicle, n: int, variation: Variation, seed: int
) -> list[tuple[Vehicle, tuple[float, float, float], int]]:
    """``n`` varied vehicles (:func:`draw_variant` 0 .. n - 1)."""
    return [draw_variant(vehicle, variation, seed, i) for i in range(n)]


def _run_chunk(
    params: Mapping[str, object],
    airframe: Airframe,
    scenario: Scenario,
    chunk: Sequence[tuple[int, Vehicle, tuple[float, float, float], int]],
    noise: float,
    rate_hz: float,
    substeps: int,
    allocator: str = FIRMWARE,
) -> list[Outcome]:
    out = []
    for index, vehicle, wind, seed in chunk:
        r = simulate(
            params,
            airframe,
            scenario,
            rate_hz=rate_hz,
            substeps=substeps,
            sensors=SensorModel(gyro_noise_rad_s=noise, seed=seed),
            vehicle=vehicle,
            wind_ned_m_s=wind,
            allocator=allocator,
        )
        out.append(Outcome(index, r.verdict, r.reason, r.crash_t_s, r.criteria))
    return out


def monte_carlo(
    params: ParamSet | Mapping[str, object],
    airframe: Airframe,
    scenario: Scenario,
    n: int,
    *,
    variation: Variation | None = None,
    seed: int = 0,
    engine: str = "local",
    workers: int | None = None,
    rate_hz: float = 500.0,
    substeps: int = 2,
    allocator: str = FIRMWARE,
    progress: Callable[[int, int], None] | None = None,
) -> MonteCarloResult:
    """Fly ``n`` random variants of ``airframe`` through ``scenario``.

    Parameters
    ----------
    params, airframe, scenario, rate_hz, substeps
        As in :func:`flightmix.sim.simulate`.
    n
        Number of flights (>= 1).
    variation
        The random variations (default :class:`Variation`).
    seed
        Seed of the draws (the same seed gives the same flights).
    engine
        ``"local"``: a process pool on this machine (``workers`` processes, default every
        core; 1 runs in this process). ``"dask"``: ``dask.compute`` (a cluster's client if
        one is active).
    allocator
        The allocation strategy that drives the motors in every flight, as in
        :func:`flightmix.sim.simulate` (default the firmware's own mix).
    progress
        Called with (flights done, n) as flights finish (not with the dask engine).
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise SimError(f"n: expected a number of flights >= 1, got {n!r}")
    if engine not in ("local", "dask"):
        raise SimError(f"engine: expected 'local' or 'dask', got {engine!r}")
    check_allocator_name(allocator)
    variation = variation or Variation()
    pmap: Mapping[str, object] = (
        {k: params.value(k) for k in params} if isinstance(params, ParamSet) else dict(params)
    )
    base = sim_vehicle(airframe)
    drawn = draw_variants(base, n, variation, seed)
    items = [(i, v, w, s) for i, (v, w, s) in enumerate(drawn)]
    n_workers = workers or os.cpu_count() or 1
    n_chunks = max(1, min(n, 8 * n_workers))
    chunks = [items[c::n_chunks] for c in range(n_chunks)]
    noise = variation.gyro_noise_rad_s
    results: list[Outcome] = []
    if engine == "dask":
        try:
            dask: Any = importlib.import_module("dask")
        except ImportError:
            raise SimError("engine='dask' needs dask: pip install 'flightmix[dask]'") from None
        tasks = [
            dask.delayed(_run_chunk)(
                pmap, airframe, scenario, c, noise, rate_hz, substeps, allocator
            )
            for c in chunks
        ]
        for part in dask.compute(*tasks, scheduler=_dask_scheduler()):
            results.extend(part)
    elif n_workers == 1:
        for c in chunks:
            results.extend(
                _run_chunk(pmap, airframe, scenario, c, noise, rate_hz, substeps, allocator)
            )
            if progress is not None:
                progress(len(results), n)
    else:
        ctx: Any = None
        if "fork" in multiprocessing.get_all_start_methods():
            ctx = multiprocessing.get_context("fork")
        with ProcessPoolExecutor(max_workers=n_workers, mp_context=ctx) as pool:
            futures = [
                pool.submit(
                    _run_chunk, pmap, airframe, scenario, c, noise, rate_hz, substeps, allocator
                )
                for c in chunks
            ]
            for f in as_completed(futures):
                results.extend(f.result())
                if progress is not None:
                    progress(len(results), n)
    results.sort(key=lambda o: o.index)
    return MonteCarloResult(n, sum(o.flew for o in results), tuple(results), seed)


def _dask_scheduler() -> str | None:
    """The active distributed client if there is one (None lets dask use it), else processes."""
    try:
        distributed: Any = importlib.import_module("distributed")
        distributed.get_client()
        return None
    except (ImportError, ValueError):
        return "processes"

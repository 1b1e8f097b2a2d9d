"""axel.sweep: parameter studies over plans, locally or on a Dask cluster.

``plans(dem, anchors_goals, mus, client=None, **options)`` plans every (anchor, goal) pair
for every friction coefficient μ and returns one row per plan: a pandas ``DataFrame`` when
pandas is installed, else a list of dicts. Each process builds one ``Planner`` for the DEM
and the options, and derives the one for each μ from it (``Planner.with_mu``, which shares
the terrain and obstacles and recomputes only the controllable angles).

With ``client`` (a ``dask.distributed.Client``) the plans run on its workers. The DEM is
scattered once to every worker and kept there while the ``Dem`` object lives: a later sweep
on the same ``Dem`` and client sends nothing again, and its workers plan with the planners
they already built (kept in a small per-process cache). The plans go out in tasks of several
plans each (not one per plan), all in one graph, heaviest first by estimated cost (the
anchor–goal distance) and in shrinking sizes, as a guided schedule does: the large first
tasks keep the scheduler's work small, the small last ones keep the workers finishing
together. Without a client they run here. ``pip install "./crates/axel-py[dask]"`` brings
dask.distributed and pandas.

Columns: ``mu``, ``anchor_x_m``, ``anchor_y_m``, ``goal_x_m``, ``goal_y_m``, ``feasible``,
``reason`` (``None``, or why no round trip exists), ``sleeve_rank``, ``intermediate_anchors``,
``descent_length_m``, ``ascent_length_m``, ``max_tension_n`` (``None`` where infeasible) and
``plan`` (the ``Plan``, or ``None``).

``missions(dem, target_sets, mus, client=None, mission_options=None, **options)`` does the same
for missions: every (anchor, targets) set for every μ, one ``Planner.mission`` each (the
``mission_options``: ``order``, ``cost``, ``speed_m_s``, ``dwell_s``, ``retreat``,
``max_exact``), on the same scattered DEM, cached planners and guided tasks (a mission's
estimated cost: its targets' distances from the anchor, times the number of targets).
Columns: ``mu``, ``set`` (index into ``target_sets``), ``anchor_x_m``, ``anchor_y_m``,
``targets``, ``visited``, ``unvisited``, ``order`` (visit order, indices into the set's
targets), ``length_m``, ``time_s``, ``peak_tension_n``, ``peak_anchor_tension_n``,
``unvisited_reasons`` (``{target: message}``) and ``mission_json`` (the mission as
``Mission.to_json`` writes it: a ``Mission`` holds its planner and does not travel between
processes).
"""

from __future__ import annotations

import math
import weakref
from collections import OrderedDict
from collections.abc import Iterable, Sequence
from typing import Any

from axel._axel import Dem, Mission, Plan, Planner
from axel.errors import InfeasiblePlan

__all__ = ["missions", "plans", "worker_env"]

Point = Sequence[float]

# The DEMs scattered so far, per Dem object, by client: {id(client): future}. An entry goes
# (and the cluster lets the data go) when its Dem does.
_SCATTERED: weakref.WeakKeyDictionary[Dem, dict[int, Any]] = weakref.WeakKeyDictionary()


def _scattered(client: Any, dem: Dem) -> Any:
    """The future of ``dem`` on every worker of ``client``: scattered on the first sweep, the
    same one after (unless that client's copy was lost)."""
    per_client = _SCATTERED.setdefault(dem, {})
    future = per_client.get(id(client))
    if future is None or future.client is not client or future.status != "finished":
        [future] = client.scatter([dem], broadcast=True, hash=False)
        per_client[id(client)] = future
    return future


# Planners built in this process, by (the DEM's future key, options) and μ: a worker builds
# each once, for every sweep on that DEM.
_PLANNERS: OrderedDict[tuple[Any, ...], Planner] = OrderedDict()
_CACHE_SIZE = 16


def _cached(key: tuple[Any, ...], build: Any) -> Planner:
    planner = _PLANNERS.get(key)
    if planner is None:
        planner = build()
        _PLANNERS[key] = planner
        while len(_PLANNERS) > _CACHE_SIZE:
            _PLANNERS.popitem(last=False)
    else:
        _PLANNERS.move_to_end(key)
    return planner


def _planner(dem_key: str, dem: Dem, mu: float, options: dict[str, Any]) -> Planner:
    """The planner for ``mu``: derived from the one planner for ``dem`` and ``options``."""
    opts = tuple(sorted(options.items()))
    base = _cached((dem_key, opts), lambda: Planner(dem, mu=mu, **options))
    return _cached((dem_key, opts, mu), lambda: base.with_mu(mu))


def _row(planner: Planner, mu: float, anchor: Point, goal: Point) -> dict[str, Any]:
    row: dict[str, Any] = {
        "mu": float(mu),
        "anchor_x_m": float(anchor[0]),
        "anchor_y_m": float(anchor[1]),
        "goal_x_m": float(goal[0]),
        "goal_y_m": float(goal[1]),
    }
    try:
        p: Plan | None = planner.plan((float(anchor[0]), float(anchor[1])), (float(goal[0]), float(goal[1])))
    except InfeasiblePlan as e:
        p = None
        reason: str | None = str(e)
    else:
        reason = None
    row.update(
        feasible=p is not None,
        reason=reason,
        sleeve_rank=None if p is None else p.sleeve_rank,
        intermediate_anchors=None if p is None else len(p.intermediate_anchors),
        descent_length_m=None if p is None else p.descent_length_m,
        ascent_length_m=None if p is None else p.ascent_length_m,
        max_tension_n=None if p is None else p.max_tension_n,
        plan=p,
    )
    return row


def _task(
    dem_key: str, dem: Dem, jobs: list[tuple[float, Point, Point]], options: dict[str, Any]
) -> list[dict[str, Any]]:
    """A group of plans on a worker (module-level, so workers import it by name)."""
    return [_row(_planner(dem_key, dem, mu, options), mu, a, g) for mu, a, g in jobs]


# The guided schedule: each task takes this share of the plans not yet given out, over the
# workers' threads (1/4: of 64 plans on 2 threads, the first task holds 8 and the last ones a
# single plan, 21 tasks in all). On the bench's 64 plans (2 workers, 2 cores) a sweep took a
# median 0.59 s at 1/4, 0.63 s at 1/2 (13 tasks: the last ones too large to even the workers
# out) and 0.65 s at 1/8 (33 tasks: the client and scheduler spend about 2.6 ms of CPU a task,
# on the workers' cores).
_GUIDED_SHARE = 0.25


def _estimated_cost(job: tuple[float, Point, Point]) -> float:
    """A plan's cost, roughly: its region, sleeves and grids grow with the anchor–goal distance."""
    _, a, g = job
    return math.hypot(g[0] - a[0], g[1] - a[1])


def _guided_groups(jobs: list[tuple[float, Point, Point]], threads: int) -> list[list[int]]:
    """The jobs' indices in tasks: heaviest first, each task ``_GUIDED_SHARE`` of what is left
    over the threads, so the sizes shrink to single plans at the end."""
    order = sorted(range(len(jobs)), key=lambda i: -_estimated_cost(jobs[i]))
    groups = []
    while order:
        n = max(1, math.ceil(_GUIDED_SHARE * len(order) / threads))
        groups.append(order[:n])
        order = order[n:]
    return groups


def worker_env(threads_per_worker: int = 1) -> dict[str, str]:
    """The environment for Dask workers that run plans: each planner call uses a pool of
    threads (rayon) as large as the machine by default; a worker should use only as many as
    it has threads, or workers on one machine fight over its cores. Pass it as
    ``LocalCluster(..., threads_per_worker=n, env=axel.sweep.worker_env(n))``, or set
    ``RAYON_NUM_THREADS`` to the same number where a cluster's workers are started.
    """
    if int(threads_per_worker) < 1:
        raise ValueError(f"threads_per_worker must be at least 1, not {threads_per_worker!r}")
    return {"RAYON_NUM_THREADS": str(int(threads_per_worker))}


def _table(rows: list[dict[str, Any]]) -> Any:
    try:
        import pandas as pd
    except ImportError:
        return rows
    return pd.DataFrame(rows)


def plans(
    dem: Dem,
    anchors_goals: Iterable[tuple[Point, Point]],
    mus: Iterable[float],
    client: Any = None,
    **options: Any,
) -> Any:
    """Plans every (anchor, goal) in ``anchors_goals`` for every μ in ``mus``.

    ``options`` are the other ``Planner`` keyword arguments (``tether_length_m``, ``rover``,
    ...). Rows come in the order μ-major, then the pairs' order. With ``client`` (a
    ``dask.distributed.Client``) the plans run on its workers. An infeasible pair is a row
    with ``feasible=False`` and its ``reason``; any other error is raised.
    """
    pairs = []
    for i, pair in enumerate(anchors_goals):
        try:
            a, g = pair
            a, g = (float(a[0]), float(a[1])), (float(g[0]), float(g[1]))
            if len(pair[0]) != 2 or len(pair[1]) != 2:
                raise ValueError
        except (TypeError, ValueError, IndexError):
            raise ValueError(
                f"anchors_goals[{i}] must be an (anchor, goal) pair of points (x, y) in metres, "
                f"got {pair!r}"
            ) from None
        pairs.append((a, g))
    mu_list = []
    for m in mus:
        try:
            mu_list.append(float(m))
        except (TypeError, ValueError):
            raise ValueError(f"mus must be numbers (friction coefficients), got {m!r}") from None
    if "mu" in options:
        raise TypeError("give mu through mus, not as an option")
    if client is None:
        if not mu_list:
            return _table([])
        base = Planner(dem, mu=mu_list[0], **options)
        rows = []
        for mu in mu_list:
            planner = base.with_mu(mu)
            rows.extend(_row(planner, mu, a, g) for a, g in pairs)
        return _table(rows)
    dem_future = _scattered(client, dem)
    jobs = [(mu, a, g) for mu in mu_list for a, g in pairs]
    threads = max(1, sum(client.nthreads().values()))
    groups = _guided_groups(jobs, threads)
    # One graph for all the tasks, and one gather at the end: on the bench's 64 plans (2
    # workers, 2 cores) 0.53 s a sweep and 0.07 s of the client's and scheduler's CPU, against
    # 0.56 s and 0.10 s for a submit per task and each task's rows fetched as it finished.
    n = len(groups)
    futures = client.map(
        _task,
        [dem_future.key] * n,
        [dem_future] * n,
        [[jobs[i] for i in group] for group in groups],
        [options] * n,
        pure=False,
    )
    rows: list[dict[str, Any]] = [{}] * len(jobs)
    for group, chunk in zip(groups, client.gather(futures)):
        for i, row in zip(group, chunk):
            rows[i] = row
    return _table(rows)


# --- Missions ---------------------------------------------------------------------------

_MISSION_OPTIONS = ("order", "cost", "speed_m_s", "dwell_s", "retreat", "max_exact")

MissionJob = tuple[float, int, Point, list[Point]]


def _mission_row(
    planner: Planner, mu: float, k: int, anchor: Point, targets: list[Point], mission_options: dict[str, Any]
) -> dict[str, Any]:
    m: Mission = planner.mission(anchor, targets, **mission_options)
    return {
        "mu": float(mu),
        "set": k,
        "anchor_x_m": float(anchor[0]),
        "anchor_y_m": float(anchor[1]),
        "targets": len(targets),
        "visited": m.visited,
        "unvisited": len(targets) - m.visited,
        "order": m.order,
        "length_m": m.length_m,
        "time_s": m.time_s,
        "peak_tension_n": m.peak_tension_n,
        "peak_anchor_tension_n": m.peak_anchor_tension_n,
        "unvisited_reasons": {u["target"]: u["message"] for u in m.unvisited},
        "mission_json": m.to_json(),
    }


def _mission_task(
    dem_key: str, dem: Dem, jobs: list[MissionJob], options: dict[str, Any], mission_options: dict[str, Any]
) -> list[dict[str, Any]]:
    """A group of missions on a worker (module-level, so workers import it by name)."""
    return [
        _mission_row(_planner(dem_key, dem, mu, options), mu, k, a, t, mission_options) for mu, k, a, t in jobs
    ]


def _mission_cost(job: MissionJob) -> float:
    """A mission's cost, roughly: every target's first leg from the anchor, and the order's
    search over them."""
    _, _, a, targets = job
    return len(targets) * sum(math.hypot(t[0] - a[0], t[1] - a[1]) for t in targets)


def _point(p: Any, what: str) -> tuple[float, float]:
    try:
        if len(p) != 2:
            raise ValueError
        return (float(p[0]), float(p[1]))
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a point (x, y) in metres, got {p!r}") from None


def missions(
    dem: Dem,
    target_sets: Iterable[tuple[Point, Sequence[Point]]],
    mus: Iterable[float],
    client: Any = None,
    mission_options: dict[str, Any] | None = None,
    **options: Any,
) -> Any:
    """One mission per (anchor, targets) in ``target_sets`` per μ in ``mus``: rows μ-major,
    then the sets' order (see the module's doc for the columns).

    ``mission_options`` go to ``Planner.mission``; ``options`` are the other ``Planner``
    keyword arguments. With ``client`` (a ``dask.distributed.Client``) the missions run on its
    workers. Targets that cannot be visited are counted in ``unvisited`` with their reasons;
    any error (a point off the DEM, a bad option) is raised.
    """
    mopts = dict(mission_options or {})
    unknown = sorted(set(mopts) - set(_MISSION_OPTIONS))
    if unknown:
        raise TypeError(f"unknown mission options {unknown}: expected some of {list(_MISSION_OPTIONS)}")
    sets: list[tuple[tuple[float, float], list[Point]]] = []
    for i, entry in enumerate(target_sets):
        try:
            a, ts = entry
        except (TypeError, ValueError):
            raise ValueError(
                f"target_sets[{i}] must be an (anchor, targets) pair, got {entry!r}"
            ) from None
        anchor = _point(a, f"target_sets[{i}]'s anchor")
        targets = [_point(t, f"target_sets[{i}]'s target {j}") for j, t in enumerate(ts)]
        if not targets:
            raise ValueError(f"target_sets[{i}] has no target")
        sets.append((anchor, targets))
    mu_list = []
    for m in mus:
        try:
            mu_list.append(float(m))
        except (TypeError, ValueError):
            raise ValueError(f"mus must be numbers (friction coefficients), got {m!r}") from None
    if "mu" in options:
        raise TypeError("give mu through mus, not as an option")
    jobs: list[MissionJob] = [(mu, k, a, t) for mu in mu_list for k, (a, t) in enumerate(sets)]
    if client is None:
        if not jobs:
            return _table([])
        base = Planner(dem, mu=mu_list[0], **options)
        rows = []
        for mu in mu_list:
            planner = base.with_mu(mu)
            rows.extend(_mission_row(planner, mu, k, a, t, mopts) for k, (a, t) in enumerate(sets))
        return _table(rows)
    dem_future = _scattered(client, dem)
    threads = max(1, sum(client.nthreads().values()))
    order = sorted(range(len(jobs)), key=lambda i: -_mission_cost(jobs[i]))
    groups = []
    while order:
        n = max(1, math.ceil(_GUIDED_SHARE * len(order) / threads))
        groups.append(order[:n])
        order = order[n:]
    n = len(groups)
    futures = client.map(
        _mission_task,
        [dem_future.key] * n,
        [dem_future] * n,
        [[jobs[i] for i in group] for group in groups],
        [options] * n,
        [mopts] * n,
        pure=False,
    )
    rows: list[dict[str, Any]] = [{}] * len(jobs)
    for group, chunk in zip(groups, client.gather(futures)):
        for i, row in zip(group, chunk):
            rows[i] = row
    return _table(rows)

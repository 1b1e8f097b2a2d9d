"""axel.sweep: parameter studies over plans, locally or on a Dask cluster.

``plans(dem, anchors_goals, mus, client=None, **options)`` plans every (anchor, goal) pair
for every friction coefficient μ and returns one row per plan: a pandas ``DataFrame`` when
pandas is installed, else a list of dicts. With ``client`` (a ``dask.distributed.Client``)
the plans run on its workers: the DEM is scattered once to every worker, the plans go out
in a few tasks per worker (not one per plan), each task taking every n-th plan of the list
so that near and far goals and every μ are spread over the tasks and they cost about the
same; each worker builds one ``Planner`` per μ (cheap beside a plan; kept in a small
per-process cache) and plans its share; without a client they run here, one ``Planner``
per μ. ``pip install "./crates/axel-py[dask]"``
brings dask.distributed and pandas.

Columns: ``mu``, ``anchor_x_m``, ``anchor_y_m``, ``goal_x_m``, ``goal_y_m``, ``feasible``,
``reason`` (``None``, or why no round trip exists), ``sleeve_rank``, ``intermediate_anchors``,
``descent_length_m``, ``ascent_length_m``, ``max_tension_n`` (``None`` where infeasible) and
``plan`` (the ``Plan``, or ``None``).
"""

from __future__ import annotations

import uuid
from collections import OrderedDict
from collections.abc import Iterable, Sequence
from typing import Any

from axel._axel import Dem, Plan, Planner
from axel.errors import InfeasiblePlan

__all__ = ["plans", "worker_env"]

Point = Sequence[float]

# Planners built in this process, by (sweep token, μ, options): a worker builds each once.
_PLANNERS: OrderedDict[tuple[Any, ...], Planner] = OrderedDict()
_CACHE_SIZE = 8


def _planner(token: str, dem: Dem, mu: float, options: dict[str, Any]) -> Planner:
    key = (token, mu, tuple(sorted(options.items())))
    planner = _PLANNERS.get(key)
    if planner is None:
        planner = Planner(dem, mu=mu, **options)
        _PLANNERS[key] = planner
        while len(_PLANNERS) > _CACHE_SIZE:
            _PLANNERS.popitem(last=False)
    else:
        _PLANNERS.move_to_end(key)
    return planner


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
    token: str, dem: Dem, jobs: list[tuple[float, Point, Point]], options: dict[str, Any]
) -> list[dict[str, Any]]:
    """A run of consecutive plans on a worker (module-level, so workers import it by name)."""
    return [_row(_planner(token, dem, mu, options), mu, a, g) for mu, a, g in jobs]


# Tasks per worker thread: a few, so that the workers stay balanced while the scheduler (on this
# machine's cores too, with a LocalCluster) handles a few tasks rather than one per plan. (Runs
# of consecutive plans instead of interleaved shares left one worker with the far goals: 1.3x
# on 2 workers against 1.5-1.6x interleaved, on the bench's 64 plans, 2 cores.)
_TASKS_PER_WORKER = 4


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
    pairs = [(tuple(a), tuple(g)) for a, g in anchors_goals]
    mu_list = [float(m) for m in mus]
    if "mu" in options:
        raise TypeError("give mu through mus, not as an option")
    if client is None:
        rows = []
        for mu in mu_list:
            planner = Planner(dem, mu=mu, **options)
            rows.extend(_row(planner, mu, a, g) for a, g in pairs)
        return _table(rows)
    token = uuid.uuid4().hex
    [dem_future] = client.scatter([dem], broadcast=True, hash=False)
    jobs = [(mu, a, g) for mu in mu_list for a, g in pairs]
    threads = max(1, sum(client.nthreads().values()))
    n_tasks = min(len(jobs), _TASKS_PER_WORKER * threads)
    # Task k takes every n_tasks-th job from k on: each task gets a share of every part of the
    # list (near and far goals, every μ), so the tasks cost about the same.
    shares = [range(k, len(jobs), n_tasks) for k in range(n_tasks)]
    futures = [
        client.submit(_task, token, dem_future, [jobs[i] for i in share], options, pure=False)
        for share in shares
    ]
    rows: list[dict[str, Any]] = [{}] * len(jobs)
    for share, chunk in zip(shares, client.gather(futures)):
        for i, row in zip(share, chunk):
            rows[i] = row
    return _table(rows)

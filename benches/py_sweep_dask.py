"""Bench: 64 plans through axel.sweep.plans on a Dask LocalCluster of 2 workers against 1
worker (one thread each, separate processes, each worker's planner threads limited to its
one thread by ``axel.sweep.worker_env``), target ≥ 1.6× faster on 2.

The DEM is the §4.7 wall cut to 300 m wide strips, 900 m and 1600 m long by default
(`--length-m L ...`: the goals move down each strip in proportion, so each plan's descent is
longer and heavier on a longer strip); 4 values of μ × 16 goals = 64 plans. Each
configuration runs `--runs` times, the 1-worker and the 2-worker sweeps in turns, each on a
cluster started for it and warmed by one small sweep on another DEM (so each timed sweep
sends its DEM and builds its planners, as a first sweep does). Printed: the medians, the
speed-up (of the medians, and turn by turn), the cores the workers really got (their CPU
seconds over the wall time) and the load average; and beside them the machine's own limit,
the same 64 plans split over 2 plain processes (balanced by estimated cost) against 1,
without Dask. On a machine with fewer free cores than workers the speed-up cannot reach 2:
read it beside the load average.

    python benches/py_sweep_dask.py [--runs 7] [--length-m 900 1600]
"""

import argparse
import multiprocessing
import os
import statistics
import time

from dask.distributed import Client, LocalCluster

import axel

MUS = [0.2, 0.3, 0.4, 0.6]
ANCHOR = (150.0, 120.0)
GOALS = [(40.0 + 15.0 * i, 500.0 + 22.0 * i) for i in range(16)]


def goals_for(length_m: float) -> list[tuple[float, float]]:
    """The goals on a strip of ``length_m``: as far down it, in proportion, as on 900 m."""
    k = length_m / 900.0
    return [(x, ANCHOR[1] + (y - ANCHOR[1]) * k) for x, y in GOALS]


def cpu_s(client: Client) -> float:
    """CPU seconds the workers' processes have used so far, summed."""
    return sum(client.run(time.process_time).values())


def cluster(n_workers: int) -> LocalCluster:
    return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None,
                        env=axel.sweep.worker_env(1))


def sweep(client: Client, dem: axel.Dem, pairs: list) -> tuple[float, float]:
    """One sweep of the 64 plans: its wall time and the cores the workers got meanwhile."""
    c0, t0 = cpu_s(client), time.perf_counter()
    table = axel.sweep.plans(dem, pairs, MUS, client=client)
    wall = time.perf_counter() - t0
    assert len(table) == 64
    return wall, (cpu_s(client) - c0) / wall


def timed(dem: axel.Dem, goals: list, runs: int) -> tuple[list, list]:
    """``runs`` sweeps on 1 worker and on 2, taken in turns (1, 2, 1, 2, ...), each on a
    cluster of its own started for it (and warmed by a small sweep first), so that a change in
    the machine's load between runs falls on both and no idle cluster runs beside a timed one."""
    pairs = [(ANCHOR, g) for g in goals]
    # The warm-up sweep (imports, first use) is on a DEM of its own, so that each timed sweep
    # sends its DEM and builds its planners (a later sweep on the same Dem would not).
    small = axel.synthetic_wall(width_m=300.0, length_m=400.0)
    warm = [(ANCHOR, (150.0, 350.0))] * 2
    runs_1, runs_2 = [], []
    for _ in range(runs):
        for n_workers, out in ((1, runs_1), (2, runs_2)):
            with cluster(n_workers) as c, Client(c) as client:
                axel.sweep.plans(small, warm, MUS[:1], client=client)
                out.append(sweep(client, dem, pairs))
    return runs_1, runs_2


def _balanced_share(jobs: list, k: int, n: int) -> list:
    """Share ``k`` of ``n`` of the jobs, balanced by the sweep's own cost estimate (the
    anchor–goal distance): heaviest first, each to the share with the least so far."""
    cost = lambda job: axel.sweep._estimated_cost((job[0], ANCHOR, job[1]))  # noqa: E731
    loads, shares = [0.0] * n, [[] for _ in range(n)]
    for job in sorted(jobs, key=lambda j: -cost(j)):
        i = loads.index(min(loads))
        shares[i].append(job)
        loads[i] += cost(job)
    return shares[k]


def _plan_share(job: tuple[float, list, int, int]) -> float:
    """In a fresh process (one planner thread): share ``k`` of ``n`` of the 64 plans, timed."""
    length_m, goals, k, n = job
    dem = axel.synthetic_wall(width_m=300.0, length_m=length_m)
    planners = {mu: axel.Planner(dem, mu=mu) for mu in MUS}
    jobs = _balanced_share([(mu, g) for mu in MUS for g in goals], k, n)
    t0 = time.perf_counter()
    for mu, g in jobs:
        try:
            planners[mu].plan(ANCHOR, g)
        except axel.InfeasiblePlan:
            pass
    return time.perf_counter() - t0


def ceiling(length_m: float, goals: list, runs: int) -> float:
    """The machine's own limit, without Dask: the 64 plans split over 2 plain processes
    (balanced by the estimated cost) against all in 1 (each timed from its first plan, so process start-up is not counted):
    the median of 1 process's time over the slower of the 2."""
    ctx = multiprocessing.get_context("spawn")
    ratios = []
    env = os.environ.get("RAYON_NUM_THREADS")
    os.environ["RAYON_NUM_THREADS"] = "1"
    try:
        for _ in range(runs):
            with ctx.Pool(1) as pool:
                (one,) = pool.map(_plan_share, [(length_m, goals, 0, 1)])
            with ctx.Pool(2) as pool:
                two = max(pool.map(_plan_share, [(length_m, goals, 0, 2), (length_m, goals, 1, 2)]))
            ratios.append(one / two)
    finally:
        if env is None:
            os.environ.pop("RAYON_NUM_THREADS", None)
        else:
            os.environ["RAYON_NUM_THREADS"] = env
    return statistics.median(ratios)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument(
        "--length-m",
        type=float,
        nargs="+",
        default=[900.0, 1600.0],
        help="lengths of the wall strip, metres, each measured in turn (longer: heavier plans, "
        "less Dask overhead per plan)",
    )
    args = ap.parse_args()
    print(f"load average before: {os.getloadavg()}  cpus: {os.cpu_count()}")
    for length_m in args.length_m:
        dem = axel.synthetic_wall(width_m=300.0, length_m=length_m)
        goals = goals_for(length_m)
        runs_1, runs_2 = timed(dem, goals, args.runs)
        one, two = [w for w, _ in runs_1], [w for w, _ in runs_2]
        m1, m2 = statistics.median(one), statistics.median(two)
        # Cores the workers really got: their CPU seconds over the wall time (2 workers on 2
        # idle cores would show about 2).
        c1 = statistics.median(c for _, c in runs_1)
        c2 = statistics.median(c for _, c in runs_2)
        turns = sorted(a / b for a, b in zip(one, two))
        print(f"strip {length_m:.0f} m ({m1 / 64 * 1e3:.0f} ms a plan on 1 worker):")
        print(f"  1 worker : median {m1:.2f} s  {['%.2f' % t for t in one]}  cores used {c1:.2f}")
        print(f"  2 workers: median {m2:.2f} s  {['%.2f' % t for t in two]}  cores used {c2:.2f}")
        print(f"  speed-up 2 vs 1 workers: {m1 / m2:.2f}x  (target >= 1.6); turn by turn "
              f"{['%.2f' % r for r in turns]}")
        limit = ceiling(length_m, goals, args.runs)
        print(f"  the machine without Dask, 2 vs 1 plain processes: {limit:.2f}x "
              f"(Dask reaches {m1 / m2 / limit:.0%} of it)")
    print(f"load average after: {os.getloadavg()}")

if __name__ == "__main__":
    main()

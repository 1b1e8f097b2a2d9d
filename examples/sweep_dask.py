"""The Fig. 4.21 μ sweep over several goals on a Dask cluster: every (anchor, goal) pair
planned for every friction coefficient μ, one row per plan.

    python examples/sweep_dask.py                      # a LocalCluster(n_workers=2)
    python examples/sweep_dask.py tcp://host:8786      # a running cluster's scheduler

Needs ``pip install "./crates/axel-py[dask]"`` (dask.distributed, pandas).
"""

import sys

from dask.distributed import Client, LocalCluster

import axel

MUS = [0.15, 0.2, 0.3, 0.4, 0.6]  # Fig. 4.21: the reachable set grows with μ
ANCHOR = (150.0, 120.0)
GOALS = [(140.0, 850.0), (60.0, 700.0), (250.0, 800.0), (150.0, 500.0)]


def main(address=None):
    # The §4.7 wall, cut to 300 m x 900 m so the sweep runs in seconds.
    dem = axel.terrain.synthetic_wall(width_m=300.0, length_m=900.0)
    if address is None:
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      env=axel.sweep.worker_env(1))
        client = Client(cluster)
    else:
        cluster, client = None, Client(address)
    try:
        table = axel.sweep.plans(dem, [(ANCHOR, g) for g in GOALS], MUS, client=client)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    cols = ["mu", "goal_x_m", "goal_y_m", "feasible", "descent_length_m", "max_tension_n"]
    print(table[cols].to_string(index=False))
    for row in table[~table["feasible"]].itertuples():
        print(f"mu {row.mu} goal ({row.goal_x_m:g}, {row.goal_y_m:g}): {row.reason[:110]}")
    print("feasible goals per mu:", table.groupby("mu")["feasible"].sum().to_dict())
    return table


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)

"""One `Planner` used from 8 Python threads at once (each plan releases the GIL) gives
exactly the serial results, and Ctrl-C (a real SIGINT) during that work raises
`KeyboardInterrupt` within a second and leaves the planner usable.

The DEM is a 300 m x 900 m piece of the seeded synthetic wall; the default run plans 12
anchor/goal pairs twice over on 8 threads (a few seconds); `AXEL_SOAK=1` makes it 96 pairs,
8 times over (a soak, outside the default run)."""

import json
import os
import random
import signal
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import axel

SOAK = os.environ.get("AXEL_SOAK") == "1"
PAIRS = 96 if SOAK else 12
ROUNDS = 8 if SOAK else 2
THREADS = 8


def pairs(n):
    """`n` seeded anchor/goal pairs: anchors near the top of the wall, goals 500-860 m down."""
    rng = random.Random(27)
    return [((rng.uniform(50, 250), rng.uniform(20, 80)), (rng.uniform(50, 250), rng.uniform(600, 880)))
            for _ in range(n)]


def outcome(planner, pair):
    """The whole result of one plan: its JSON (every waypoint, tension and anchor) less the
    stage timings (wall-clock seconds, different on every run), or the infeasibility's
    message and details."""
    try:
        doc = json.loads(planner.plan(*pair).to_json())
        del doc["timings"]
        return ("plan", json.dumps(doc))
    except axel.InfeasiblePlan as e:
        return ("infeasible", str(e), repr(e.details))


def planner_dem():
    return axel.synthetic_wall(width_m=300.0, length_m=900.0)


@pytest.fixture(scope="module")
def case():
    planner = axel.Planner(planner_dem(), mu=0.3)
    todo = pairs(PAIRS)
    serial = {p: outcome(planner, p) for p in todo}
    feasible = sum(o[0] == "plan" for o in serial.values())
    # Both kinds of result are compared, and most pairs plan.
    assert feasible >= PAIRS // 2 and feasible < PAIRS, feasible
    return planner, todo, serial


def test_eight_threads_on_one_planner_give_the_serial_results(case):
    planner, todo, serial = case
    work = [p for _ in range(ROUNDS) for p in todo]
    random.Random(1).shuffle(work)
    spans = []

    def timed(p):
        t0 = time.monotonic()
        out = outcome(planner, p)
        spans.append((t0, time.monotonic()))
        return p, out

    with ThreadPoolExecutor(THREADS) as pool:
        results = list(pool.map(timed, work))
    assert len(results) == len(work)
    for p, out in results:
        assert out == serial[p], p
    # The plans overlapped (the GIL was released): with it held, no call could start while
    # another was in flight.
    events = sorted([(t0, 1) for t0, _ in spans] + [(t1, -1) for _, t1 in spans])
    depth = peak = 0
    for _, step in events:
        depth += step
        peak = max(peak, depth)
    assert peak >= 2, peak


def _interrupt_concurrent_plans(planner, todo, main_plan):
    """Seven threads plan `todo` in a loop on `planner`; the main thread meanwhile runs
    `main_plan(progress)` (a plan of its own) in a loop, or when it is None waits on the
    threads. A SIGINT is sent to the main thread 0.3 s in. Returns the seconds from the
    signal to the `KeyboardInterrupt`, the stages the main thread's last plan had reported
    by then, and the errors the threads met."""
    stop = threading.Event()
    errors = []

    def worker(i):
        try:
            k = i
            while not stop.is_set():
                outcome(planner, todo[k % len(todo)])
                k += 1
        except BaseException as e:  # noqa: BLE001 - anything here is a failure
            errors.append(e)

    threads = [threading.Thread(target=worker, args=(i,), daemon=True) for i in range(THREADS - 1)]
    for t in threads:
        t.start()
    sent = []
    stages = []
    main = threading.main_thread().ident

    def interrupt():
        sent.append(time.monotonic())
        signal.pthread_kill(main, signal.SIGINT)

    timer = threading.Timer(0.3, interrupt)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            while True:
                if main_plan is None:
                    threads[0].join(0.05)
                else:
                    stages.clear()
                    main_plan(lambda stage, done, total: stages.append(stage))
        caught = time.monotonic()
    finally:
        timer.join()
        stop.set()
        for t in threads:
            t.join(60.0)
    assert not any(t.is_alive() for t in threads)
    return caught - sent[0], list(stages), errors


@pytest.mark.parametrize("main_plans", [True, False], ids=["main-thread-planning", "main-thread-waiting"])
def test_ctrl_c_during_concurrent_plans_returns_within_a_second_and_the_planner_still_plans(case, main_plans):
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    planner, todo, serial = case
    main_plan = None
    if main_plans:
        # The main thread's own plan takes over a second even alone (about 1 s on one core
        # of a 2-core machine, about 4 s beside the seven threads): an interrupt that waited
        # for it to finish would be late. It examines up to 100 sleeves, none admits a plan.
        slow = axel.Planner(planner_dem(), mu=0.3, max_sleeves=100, all_classes=True)
        pair = ((101.87, 34.06), (249.13, 731.67))

        def main_plan(progress):
            with pytest.raises(axel.InfeasiblePlan):
                slow.plan(*pair, progress=progress)

    waited, stages, errors = _interrupt_concurrent_plans(planner, todo, main_plan)
    assert waited < 1.0, waited
    assert errors == []
    if main_plans:
        # Interrupted in flight: the call had not finished (queued behind the threads' plans
        # on the pool, or running).
        assert "done" not in stages, stages
    print(f"SIGINT to KeyboardInterrupt: {waited * 1e3:.1f} ms")
    # Usable afterwards: every pair plans as it did before.
    for p in todo:
        assert outcome(planner, p) == serial[p], p

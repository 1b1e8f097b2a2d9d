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


def slow_plan():
    """A plan of over a second even alone (1-2.5 s on one core of a 2-core machine, more beside
    other plans), with no call back into Python on the way: it examines 100 sleeves of every
    class and none admits a plan (each fails its passability walk: an intermediate anchor is
    impassable). The pair before, ((101.87, 34.06), (249.13, 731.67)), failed only because its
    goal's cell was left out of every grid (a goal off its cell's centre); it now plans."""
    slow = axel.Planner(planner_dem(), mu=0.3, max_sleeves=100, all_classes=True)
    pair = ((106.17, 49.14), (203.95, 793.45))

    def run():
        with pytest.raises(axel.InfeasiblePlan):
            slow.plan(*pair)

    return run


def test_eight_threads_on_one_planner_give_the_serial_results(case):
    planner, todo, serial = case
    work = [p for _ in range(ROUNDS) for p in todo]
    random.Random(1).shuffle(work)
    done_at = []

    def timed(p):
        out = outcome(planner, p)
        done_at.append(time.monotonic())
        return p, out

    slow = slow_plan()

    def witness():
        t0 = time.monotonic()
        slow()
        return t0, time.monotonic()

    with ThreadPoolExecutor(THREADS + 1) as pool:
        long_call = pool.submit(witness)
        results = list(pool.map(timed, work))
        t0, t1 = long_call.result()
    assert len(results) == len(work)
    for p, out in results:
        assert out == serial[p], p
    # The plans ran at once (the GIL released while each ran): other threads' plans ended
    # while the long one was in its call. Had the call held the GIL, no other thread could
    # have come back from its plan until it ended.
    during = [t for t in done_at if t0 < t < t1]
    assert len(during) >= 3, (len(during), t1 - t0)


def _interrupt_concurrent_plans(planner, todo, main_plan):
    """Seven threads plan `todo` in a loop on `planner`; the main thread meanwhile runs
    `main_plan()` (a plan of its own) in a loop, or when it is None waits on the threads. A
    SIGINT is sent to the main thread 0.3 s in. Returns the seconds from the signal to the
    `KeyboardInterrupt`, and the errors the threads met."""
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
                    main_plan()
        caught = time.monotonic()
    finally:
        timer.join()
        stop.set()
        for t in threads:
            t.join(60.0)
    assert not any(t.is_alive() for t in threads)
    return caught - sent[0], errors


@pytest.mark.parametrize("main_plans", [True, False], ids=["main-thread-planning", "main-thread-waiting"])
def test_ctrl_c_during_concurrent_plans_returns_within_a_second_and_the_planner_still_plans(case, main_plans):
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    planner, todo, serial = case
    main_plan = None
    in_call = []
    if main_plans:
        # The main thread's own plan takes over a second: an interrupt that waited for it to
        # finish would be late. It calls no `progress=` callback: the interpreter raises a
        # pending KeyboardInterrupt in any call back into Python, and the binding's own
        # signal check would go untested.
        slow = slow_plan()

        def main_plan():
            in_call.append(True)
            slow()
            in_call.append(False)

    waited, errors = _interrupt_concurrent_plans(planner, todo, main_plan)
    assert waited < 1.0, waited
    assert errors == []
    if main_plans:
        # Interrupted in a call (not between two).
        assert in_call[-1] is True, in_call
    print(f"SIGINT to KeyboardInterrupt: {waited * 1e3:.1f} ms")
    # Usable afterwards: every pair plans as it did before.
    for p in todo:
        assert outcome(planner, p) == serial[p], p
    wait_until_idle()


def wait_until_idle(limit_s=30.0):
    """Returns once the process uses no CPU for 0.2 s (at most `limit_s`): a plan interrupted
    by Ctrl-C finishes on its pool thread, its result unused (planning has no cancel hook), and
    the tests after this one measure their own idle CPU."""
    end = time.monotonic() + limit_s
    while time.monotonic() < end:
        c0 = time.process_time()
        time.sleep(0.2)
        if time.process_time() - c0 < 0.02:
            return

"""Synthesis and detection report their progress band by band and stop on Ctrl-C (or when
the progress callback raises) within a band: the call returns at once with the exception,
and the work on the job's threads stops too (the process goes idle)."""

import _thread
import threading
import time

import pytest

import axel

WIDTH_M = 300.0


def fractions(events, stage):
    """done / total of the events of ``stage`` (total must be known)."""
    out = []
    for s, done, total in events:
        if s == stage:
            assert total is not None and total > 0
            out.append(done / total)
    return out


def check_fractions(fs):
    assert fs, "no progress reported"
    assert all(0.0 <= f <= 1.0 for f in fs), fs
    assert all(a <= b for a, b in zip(fs, fs[1:])), fs
    assert fs[0] == 0.0 and fs[-1] == 1.0, fs


def test_synthesis_reports_fraction_done_per_band():
    events = []
    dem = axel.synthetic_wall(width_m=WIDTH_M, length_m=900.0, progress=lambda *e: events.append(e))
    fs = fractions(events, "synthesis")
    check_fractions(fs)
    # 900 rows in bands of 64 rows: 15 bands and the feature layout, each reported.
    assert len(fs) == 1 + 15 + 1
    assert events[-1] == ("done", 1, 1)
    plain = axel.synthetic_wall(width_m=WIDTH_M, length_m=900.0)
    assert (dem.heights == plain.heights).all()


def test_detection_reports_fraction_done_per_band():
    dem = axel.synthetic_wall(width_m=WIDTH_M, length_m=900.0)
    events = []
    found = axel.detect_obstacles(dem, progress=lambda *e: events.append(e))
    assert events[0][0] == "planes" and events[-1] == ("done", 1, 1)
    fs = fractions(events, "obstacles")
    check_fractions(fs)
    # 900 rows in bands of 96 rows: 10 bands, then bridging, grouping, labelling.
    assert len(fs) == 1 + 10 + 3
    assert len(found) == len(axel.detect_obstacles(dem))


def test_planner_build_reports_its_detection_per_band():
    dem = axel.synthetic_wall(width_m=WIDTH_M, length_m=900.0)
    events = []
    planner = axel.Planner(dem, progress=lambda *e: events.append(e))
    fs = fractions(events, "obstacles")
    check_fractions(fs)
    # The planner's detection: 10 bands of 96 rows, then bridging, grouping, labelling.
    assert len(fs) == 1 + 10 + 3
    assert events[-1] == ("done", 1, 1)
    assert planner.obstacle_counts[0] == len(axel.detect_obstacles(dem))


def length_for(call, wall_s):
    """A strip length (m) for which ``call(length_m)`` takes about ``wall_s`` here."""
    t0 = time.monotonic()
    call(900.0)
    per_m = max(time.monotonic() - t0, 1e-3) / 900.0
    return min(wall_s / per_m, 200_000.0)


def cpu_while_idle(seconds):
    """CPU time the whole process (every thread) uses in the next ``seconds`` of wall time."""
    c0 = time.process_time()
    time.sleep(seconds)
    return time.process_time() - c0


@pytest.fixture(scope="module")
def long_dem():
    """A strip whose detection takes about 4 s here."""
    probe = axel.synthetic_wall(width_m=WIDTH_M, length_m=900.0)
    t0 = time.monotonic()
    axel.detect_obstacles(probe)
    per_m = max(time.monotonic() - t0, 1e-3) / 900.0
    return axel.synthetic_wall(width_m=WIDTH_M, length_m=min(4.0 / per_m, 60_000.0))


def synthesis_job():
    length = length_for(lambda m: axel.synthetic_wall(width_m=WIDTH_M, length_m=m), 4.0)
    return "synthesis", lambda progress: axel.synthetic_wall(
        width_m=WIDTH_M, length_m=length, progress=progress)


def detection_job(dem):
    return "obstacles", lambda progress: axel.detect_obstacles(dem, progress=progress)


def planner_job(dem):
    return "obstacles", lambda progress: axel.Planner(dem, progress=progress)


@pytest.mark.parametrize("which", ["synthesis", "detection", "planner"])
@pytest.mark.parametrize("how", ["sigint", "callback raises"])
def test_ctrl_c_stops_the_work_mid_run(which, how, request):
    if which == "synthesis":
        stage, run = synthesis_job()
    else:
        job = detection_job if which == "detection" else planner_job
        stage, run = job(request.getfixturevalue("long_dem"))
    seen = []
    interrupted = []  # when the interrupt was raised (monotonic seconds)

    def sigint():
        _thread.interrupt_main()

    # The interrupt comes at 10 % of the work, however fast the build is (a SIGINT on a
    # timer could come after a release build had finished), from another thread: it lands
    # while the main thread waits in the binding, not inside this callback.
    def progress(s, done, total):
        if s == stage:
            seen.append(done / total)
            if not interrupted and done / total >= 0.1:
                interrupted.append(time.monotonic())
                if how == "sigint":
                    threading.Thread(target=sigint).start()
                else:
                    raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run(progress)
    returned = time.monotonic()
    # It stopped mid-run: some progress, far from the end, and soon after the interrupt
    # (the wait wakes every 50 ms; 1 s leaves room for a loaded machine).
    assert seen and seen[-1] < 0.9, seen
    assert all(a <= b for a, b in zip(seen, seen[1:])), seen
    assert returned - interrupted[0] < 1.0, (returned - interrupted[0], seen[-1])
    # And the job's own threads stopped: a band finishing is at most tens of ms of work,
    # the seconds left of the run would keep the process busy.
    time.sleep(0.3)
    assert cpu_while_idle(1.0) < 0.15

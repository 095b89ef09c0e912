"""Threads: the GIL is released during runs, eight threads give bit for bit what one thread
gives, and the callback hook sees every output point, stops a run, and passes exceptions on
without leaking; Ctrl-C stops a long run."""
import gc
import sys
import threading
import time

import numpy as np
import pytest

import jounce

CAR = "full-car-pwl"


def run(i, model):
    return jounce.simulate(model, ic={"z": 0.02 + 0.01 * i, "beta": 0.01 * i}, t_end=1.5)


def test_eight_threads_equal_serial_bit_for_bit():
    model = jounce.Model.preset(CAR)  # one model object shared by every thread
    serial = [run(i, model) for i in range(8)]
    results = [None] * 8

    def worker(i):
        results[i] = run(i, model)

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for s, p in zip(serial, results):
        assert p is not None
        assert np.array_equal(s.t, p.t) and np.array_equal(s.y, p.y)
        assert np.array_equal(s.branch, p.branch)
        assert np.array_equal(s.events.t, p.events.t)
        assert np.array_equal(s.events.guard_index, p.events.guard_index)
        assert s.stats["steps"] == p.stats["steps"]
    assert len({r.stats["events"] for r in serial}) > 1  # the cases differ


def test_sweep_threads_equal_one_thread():
    model = jounce.Model.preset("quarter-car-pwl")
    grid = {"ic.x1": [0.01, 0.02, 0.04], "set.damper.c1_rebound": [2000, 3000, 5000]}
    one = jounce.sweep(model, grid, t_end=1, threads=1)
    four = jounce.sweep(model, grid, t_end=1, threads=4)
    assert one == four and len(one) == 9
    arr = jounce.sweep(model, grid, t_end=1, threads=2, as_array=True)
    assert list(arr["events"]) == [r["events"] for r in one]


def test_gil_is_released_during_a_run(ticks_during):
    """A pure-Python loop in the main thread advances while another thread integrates: with
    the GIL held for the whole C call it could not run until the call returned."""
    model = jounce.Model.preset(CAR)
    r, ticks = ticks_during(lambda: jounce.simulate(model, ic={"z": 0.1}, t_end=100, dt_out=0,
                                                    integrator="cvode-bdf-klu"))
    assert r.stats["steps"] > 1000
    assert ticks > 10000


def test_callback_sees_every_point_and_event():
    model = jounce.Model.preset("quarter-car-pwl")
    seen, events = [], []

    def cb(t, y, branch, event):
        if event is None:
            seen.append((t, y.copy(), branch))
        else:
            events.extend((t, *e) for e in event)

    r = jounce.simulate(model, ic={"x1": 0.05}, t_end=2, callback=cb)
    grid = r.kind == jounce.GRID
    assert len(seen) == grid.sum() > 0
    assert np.array_equal(np.array([s[0] for s in seen]), r.t[grid])
    assert np.array_equal(np.array([s[1] for s in seen]), r.y[grid])
    assert len(events) == len(r.events) > 0
    for (t, guard, d, f, to), e in zip(events, r.events):
        assert (t, guard, d, f, to) == (e.t, e.guard, e.direction, e.from_branch, e.to_branch)
    plain = jounce.simulate(model, ic={"x1": 0.05}, t_end=2)
    assert np.array_equal(plain.y, r.y)  # observing changes nothing


def test_callback_stops_the_run():
    model = jounce.Model.preset("quarter-car-pwl")
    r = jounce.simulate(model, ic={"x1": 0.05}, t_end=3, callback=lambda t, y, b, e: t >= 1.0)
    assert r.stopped and r.t[-1] == 1.0 and len(r.t) < 1100
    # stop at the first switch
    r = jounce.simulate(model, ic={"x1": 0.05}, t_end=3,
                        callback=lambda t, y, b, e: e is not None)
    assert r.stopped and len(r.events) == 1 and r.t[-1] <= r.events.t[0] < r.t[-1] + 1e-3


class Boom(Exception):
    pass


def test_callback_exception_propagates_and_nothing_leaks():
    model = jounce.Model.preset("quarter-car-pwl")
    token = object()

    def cb(t, y, branch, event):
        if t > 0.5:
            raise Boom(token)

    refs = sys.getrefcount(token), sys.getrefcount(cb)
    for _ in range(3):  # warm up caches
        with pytest.raises(Boom):
            jounce.simulate(model, ic={"x1": 0.05}, t_end=2, callback=cb)
    gc.collect()
    n_objects = len(gc.get_objects())
    for _ in range(200):
        with pytest.raises(Boom) as e:
            jounce.simulate(model, ic={"x1": 0.05}, t_end=2, callback=cb)
        assert e.value.args[0] is token
        del e
    gc.collect()
    assert (sys.getrefcount(token), sys.getrefcount(cb)) == refs
    assert len(gc.get_objects()) <= n_objects + 50
    # a callback that is not callable, or returns something without a truth value
    with pytest.raises(jounce.InputError):
        jounce.simulate(model, t_end=1, callback=3)

    class NoBool:
        def __bool__(self):
            raise Boom("bool")

    with pytest.raises(Boom):
        jounce.simulate(model, ic={"x1": 0.05}, t_end=1, callback=lambda *a: NoBool())


def test_callbacks_from_several_threads():
    model = jounce.Model.preset("quarter-car-pwl")
    counts = [0] * 4

    def worker(i):
        def cb(t, y, b, e):
            counts[i] += 1

        jounce.simulate(model, ic={"x1": 0.05}, t_end=1, callback=cb)

    ts = [threading.Thread(target=worker, args=(i,)) for i in range(4)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert len(set(counts)) == 1 and counts[0] > 1000


def test_reused_simulator_equals_a_fresh_one_and_nested_runs():
    """Runs reuse a simulator per thread, model and options: the numbers are those of a fresh
    one, also after a failed run; a callback may call simulate() again (it gets another)."""
    from jounce import _jounce, _run

    model = jounce.Model.preset("quarter-car-pwl")
    first = jounce.simulate(model, ic={"x1": 0.05}, t_end=1)
    with pytest.raises(jounce.SolverError):
        jounce.simulate(model, ic={"x1": 0.05}, t_end=1, max_steps=3)
    again = jounce.simulate(model, ic={"x1": 0.03}, t_end=1)
    again = jounce.simulate(model, ic={"x1": 0.05}, t_end=1)
    o = _run.sim_options(1)
    fresh = _jounce.simulate(_jounce.runner(model._c, **o), [0.05, 0, 0, 0])
    assert np.array_equal(first.y, again.y) and np.array_equal(first.y, fresh[0]["y"])
    inner = []

    def cb(t, y, branch, event):
        if event is not None and not inner:
            inner.append(jounce.simulate(model, ic={"x1": 0.05}, t_end=1))

    outer = jounce.simulate(model, ic={"x1": 0.05}, t_end=1, callback=cb)
    assert np.array_equal(outer.y, first.y) and np.array_equal(inner[0].y, first.y)


def test_ctrl_c_stops_a_long_run():
    """SIGINT during a run without callback reaches Python from inside the run (the observers
    check Python's signals every few thousand points), not only once the run has ended: the
    handler sees the run's simulator busy."""
    import os
    import signal

    import test_peer
    from jounce import _run

    model = jounce.Model.from_ini(test_peer.NETWORK)  # undamped: a long run at a steady pace
    jounce.simulate(model, ic={"a": 0.1}, t_end=1, dt_out=0.01, max_steps=10**9)  # its runner
    started, seen = threading.Event(), []

    def handler(sig, frame):
        seen.append(any(r.busy for r in _run._local.runners.values()))
        raise KeyboardInterrupt

    def interrupt():
        started.wait()
        time.sleep(0.05)
        os.kill(os.getpid(), signal.SIGINT)

    old = signal.signal(signal.SIGINT, handler)
    t = threading.Thread(target=interrupt)
    t.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            started.set()
            jounce.simulate(model, ic={"a": 0.1}, t_end=3000, dt_out=0.01, max_steps=10**9)
    finally:
        t.join()
        signal.signal(signal.SIGINT, old)
    assert seen == [True]

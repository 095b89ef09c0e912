"""Shared set-up of the binding's tests: the jounce program of the same build (JOUNCE_CLI, set
by ctest) and a helper that runs it and returns its output. Run by hand:
PYTHONPATH=build/python JOUNCE_CLI=build/jounce /usr/bin/python3 -m pytest python/tests
"""
import os
import subprocess
import sys
import threading

import pytest


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("JOUNCE_CLI")
    if not path or not os.access(path, os.X_OK):
        pytest.fail("JOUNCE_CLI must name the jounce program of this build")
    path = os.path.abspath(path)

    def run(*args, check=True):
        p = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"jounce {' '.join(map(str, args))}: exit {p.returncode}: "
                                 f"{p.stderr}")
        return p

    return run


@pytest.fixture
def ticks_during():
    """ticks_during(call) -> (call's result, ticks): call() runs in another thread while this
    one counts in a pure-Python loop. With the GIL held for the whole C call the loop could not
    run until the call returned (the switch interval is a whole second meanwhile), so many
    ticks say the GIL was released. On a loaded machine this thread may not be scheduled at all
    during a short call (0 ticks with the GIL released), so the call is tried up to five times
    and the most ticks are kept: a call that holds the GIL gives none in any try."""

    def once(call):
        started, done = threading.Event(), threading.Event()
        out = {}

        def worker():
            started.set()
            out["r"] = call()
            done.set()

        t = threading.Thread(target=worker)
        t.start()
        started.wait()
        ticks = 0
        while not done.is_set():
            ticks += 1
        t.join()
        return out.get("r"), ticks

    def run(call):
        old = sys.getswitchinterval()
        sys.setswitchinterval(1.0)
        try:
            best = (None, -1)
            for _ in range(5):
                r, ticks = once(call)
                if ticks > best[1]:
                    best = (r, ticks)
                if ticks > 10000:
                    break
        finally:
            sys.setswitchinterval(old)
        return best

    return run

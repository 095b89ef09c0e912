"""Shared set-up of the binding's tests: the jounce program of the same build (JOUNCE_CLI, set
by ctest) and a helper that runs it and returns its output. Run by hand:
PYTHONPATH=build/python JOUNCE_CLI=build/jounce /usr/bin/python3 -m pytest python/tests
"""
import os
import subprocess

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

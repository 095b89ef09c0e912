#!/usr/bin/python3
"""The binding's call overhead on the issue's case (full-car-pwl, z = 0.1, 5 s, dt_out 1e-3):
jounce.simulate() timed from Python against jn_sim_run in C on the same case and the same
shared library (python/examples/overhead_c.c, built as jn_py_overhead with -DJOUNCE_PYTHON=ON),
medians of N runs each, wall and CPU time, in alternating rounds (the machine may be shared).
The binding's time is everything a Python user waits for: argument checks, the model copy,
system and simulator set-up, the run with the trajectory and events collected into NumPy
arrays, and the result objects.

    /usr/bin/python3 python/examples/overhead.py [--c build/jn_py_overhead] [--repeat 21]
"""
import argparse
import json
import statistics
import subprocess
import time

import jounce


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--c", default="build/jn_py_overhead", help="the C timing program")
    ap.add_argument("--repeat", type=int, default=21)
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args()
    car = jounce.Model.preset("full-car-pwl")
    c, py_wall, py_cpu = [], [], []
    for _ in range(a.rounds):
        c.append(json.loads(subprocess.run([a.c, str(a.repeat)], check=True, capture_output=True,
                                           text=True).stdout))
        for _ in range(a.repeat):
            w0, c0 = time.perf_counter(), time.process_time()
            r = jounce.simulate(car, ic={"z": 0.1}, t_end=5)
            py_wall.append(time.perf_counter() - w0)
            py_cpu.append(time.process_time() - c0)
    med = statistics.median
    cw, cc = med(x["wall"] for x in c), med(x["cpu"] for x in c)
    tw, tc = med(x["traj_wall"] for x in c), med(x["traj_cpu"] for x in c)
    pw, pc = med(py_wall), med(py_cpu)
    print(f"full-car-pwl, z = 0.1, 5 s: {len(r.t)} rows ({c[0]['rows']} in C), {len(r.events)} "
          f"guard crossings; medians of {a.rounds} x {a.repeat} runs")
    print(f"{'':44s} {'wall ms':>8s} {'CPU ms':>8s}")
    print(f"{'jn_sim_run in C, no observer':44s} {1e3 * cw:8.2f} {1e3 * cc:8.2f}")
    print(f"{'jn_sim_run in C, rows kept in a jn_traj':44s} {1e3 * tw:8.2f} {1e3 * tc:8.2f}")
    print(f"{'jounce.simulate() from Python':44s} {1e3 * pw:8.2f} {1e3 * pc:8.2f}")
    print(f"overhead vs jn_sim_run: {100 * (pw / cw - 1):+.1f} % wall, {100 * (pc / cc - 1):+.1f} "
          f"% CPU; vs the C run keeping rows: {100 * (pw / tw - 1):+.1f} % wall, "
          f"{100 * (pc / tc - 1):+.1f} % CPU")


if __name__ == "__main__":
    main()

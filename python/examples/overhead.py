#!/usr/bin/python3
"""The binding's call overhead on the issue's case (full-car-pwl, z = 0.1, 5 s, dt_out 1e-3):
jounce.simulate() against jn_sim_run called directly in C, in the same process, on the same
libjounce.so the binding has loaded (through ctypes, so the C run pays nothing of the binding).
The three runs rotate round by round, and the CPU time of each is taken (the machine may be
shared: wall time measures the neighbours too). Reported: the medians, and the median of the
per-round ratios. The binding's time is everything a Python user waits for: argument checks, the model
copy, the automaton and simulator set-up, the run with every row and event collected into NumPy
arrays, and the result objects. The C runs reuse one simulator: without an observer (the
least a C program can spend on this case) and with the library's jn_traj keeping the same
rows (what a C program that wants the trajectory spends).

    PYTHONPATH=build/python /usr/bin/python3 python/examples/overhead.py [--repeat 200]

CPU time on a loaded machine measures the neighbours' cache traffic too. The instructions do
not: --only bare|rows|python runs just that one --repeat times, untimed, for a counter such as
callgrind (the instructions of `--only python --repeat 30` less those of `--only bare --repeat
30`, over 30, are the binding's per run; --repeat 0 is the set-up alone):

    valgrind --tool=callgrind --callgrind-out-file=/dev/null /usr/bin/python3 \
        python/examples/overhead.py --only python --repeat 30
"""
import argparse
import ctypes
import statistics
import struct
import time

import jounce


def loaded_libjounce():
    """The path of the libjounce.so this process has mapped (the binding's)."""
    with open("/proc/self/maps") as f:
        for line in f:
            path = line.split()[-1]
            if "/libjounce.so" in path:
                return path
    raise SystemExit("libjounce.so is not loaded")


def c_simulator(lib, t_end):
    vp = ctypes.c_void_p
    for name, res, args in (("jn_ctx_create", vp, [vp]),
                            ("jn_model_load", ctypes.c_int, [vp, ctypes.c_char_p, vp,
                                                             ctypes.c_int, ctypes.c_uint,
                                                             ctypes.POINTER(vp)]),
                            ("jn_model_mech", vp, [vp]),
                            ("jn_mech_system", ctypes.c_int, [vp, vp, ctypes.c_uint,
                                                              ctypes.POINTER(vp)]),
                            ("jn_sim_opts_default", None, [vp]),
                            ("jn_sim_create", ctypes.c_int, [vp, vp, vp, ctypes.POINTER(vp)]),
                            ("jn_sim_run", ctypes.c_int, [vp, vp, vp, vp]),
                            ("jn_traj_create", ctypes.c_int, [vp, ctypes.c_int,
                                                              ctypes.POINTER(vp)]),
                            ("jn_traj_attach", None, [vp, vp]), ("jn_traj_clear", None, [vp]),
                            ("jn_sim_set_output", None, [vp, vp, vp]),
                            ("jn_sim_set_event_handler", None, [vp, vp, vp])):
        fn = getattr(lib, name)
        fn.restype, fn.argtypes = res, args
    ctx, model, sys_, sim = lib.jn_ctx_create(None), vp(), vp(), vp()
    opts = ctypes.create_string_buffer(4096)  # room for jn_sim_opts
    lib.jn_sim_opts_default(opts)
    struct.pack_into("d", opts, 8, t_end)  # jn_sim_opts starts with double t0, t_end
    if (lib.jn_model_load(ctx, b"full-car-pwl", None, 0, 0, ctypes.byref(model))
            or lib.jn_mech_system(ctx, lib.jn_model_mech(model), 0, ctypes.byref(sys_))
            or lib.jn_sim_create(ctx, sys_, opts, ctypes.byref(sim))):
        raise SystemExit("the C set-up failed")
    y0, y = (ctypes.c_double * 14)(0.1), (ctypes.c_double * 14)()
    tr = vp()
    if lib.jn_traj_create(ctx, 14, ctypes.byref(tr)):
        raise SystemExit("the C set-up failed")

    def bare():
        lib.jn_sim_set_output(sim, None, None)
        lib.jn_sim_set_event_handler(sim, None, None)
        return lib.jn_sim_run(sim, y0, y, None)

    def rows():  # the same rows kept, in the library's own jn_traj
        lib.jn_traj_clear(tr)
        lib.jn_traj_attach(tr, sim)
        return lib.jn_sim_run(sim, y0, y, None)

    return bare, rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=200)
    ap.add_argument("--only", choices=("bare", "rows", "python"),
                    help="run only this one, --repeat times, untimed (for callgrind)")
    a = ap.parse_args()
    car = jounce.Model.preset("full-car-pwl")
    r = jounce.simulate(car, ic={"z": 0.1}, t_end=5)
    lib = ctypes.CDLL(loaded_libjounce())
    runs = c_simulator(lib, 5.0) + (lambda: jounce.simulate(car, ic={"z": 0.1}, t_end=5),)
    if a.only:
        run = runs[("bare", "rows", "python").index(a.only)]
        for _ in range(a.repeat):
            run()
        return
    cpu = [[], [], []]
    for i in range(a.repeat):
        for k in (i % 3, (i + 1) % 3, (i + 2) % 3):  # rotate the order
            t0 = time.process_time()
            if runs[k]() not in (0, None) and k < 2:
                raise SystemExit("the C run failed")
            cpu[k].append(time.process_time() - t0)
    med = statistics.median
    bare, rows, py = (med(c) for c in cpu)
    pair = [med(p / c for p, c in zip(cpu[2], cpu[k])) for k in (0, 1)]
    print(f"full-car-pwl, z = 0.1, 5 s: {len(r.t)} rows, {len(r.events)} guard crossings, "
          f"integrator {r.stats['integrator']}; {a.repeat} rounds, CPU time, medians")
    print(f"  jn_sim_run in C, no observer (one simulator, ctypes): {1e3 * bare:7.3f} ms")
    print(f"  jn_sim_run in C, the rows kept in a jn_traj:          {1e3 * rows:7.3f} ms")
    print(f"  jounce.simulate() from Python:                        {1e3 * py:7.3f} ms")
    print(f"  overhead vs the bare C run: {100 * (py / bare - 1):+.1f} % (median of the pairs "
          f"{100 * (pair[0] - 1):+.1f} %); vs the C run keeping the rows: "
          f"{100 * (py / rows - 1):+.1f} % ({100 * (pair[1] - 1):+.1f} %)")


if __name__ == "__main__":
    main()

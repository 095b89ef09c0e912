"""jounce.sweep: families of runs on threads, the same jobs, cases and result columns as
`jounce sweep`.

The cases are the Cartesian product of the swept values (the last key fastest). Each case
loads its own model with the swept `set.` overrides and runs with its own initial state in its
own context; the C calls release the GIL, so the cases run in parallel on a thread pool, and
the rows come back in case order whatever the number of threads. A failed case is a row with
status "failed" and the message; it never stops the sweep. Ctrl-C (KeyboardInterrupt) stops
it: the cases not yet started are dropped and the interrupt raised at once, while the cases
running finish in their threads. The jobs' figures are the library's (jounce/figures.h, and
jn_ride_run, jn_settle_run), the functions the command line's jobs call.
"""
import collections.abc
import concurrent.futures
import itertools
import math
import os

import numpy as np

from . import _check, _jounce
from ._analysis import run_settle, settle_args
from ._model import Model, _value_text
from ._run import _model, initial_state, drive_options, run, sim_options

InputError = _jounce.InputError

JOBS = ("simulate", "settle", "ride", "transmissibility", "skeleton", "nnm")
SIMULATE_COLUMNS = ("events", "final_state_norm", "max_abs_*", "steps", "warnings")
SETTLE_COLUMNS = ("initial_branch", "n_consistent", "n_switches", "first_switch_t", "first_tau",
                  "mean_tau", "n_settled", "delta_after_first_switch", "max_relative_residual",
                  "reliable", "warnings")
RIDE_COLUMNS = ("aw", "rms", "vdv", "peak", "crest", "max_working_space", "max_load_ratio",
                "max_off_fraction", "warnings")
TRANSMISSIBILITY_COLUMNS = ("peak_*", "peak_hz_*")
SKELETON_COLUMNS = ("f_linear_hz", "f_hz", "relative_shift", "floquet_max", "n_unstable")
NNM_COLUMNS = ("frequency_hz", "zeta", "master", "residual", "drift", "max_delta")
# the jobs that take no time span, and why (the command line's words)
NO_TIME_SPAN = {"transmissibility": "runs no simulation (the linear response is exact)",
                "skeleton": "takes its periods from the orbits (no time span)",
                "nnm": "checks its manifold over 10 periods of the mode (no time span)"}
ROAD_JOBS = ("simulate", "settle", "ride")
# the jobs that take no branch, and why (settle and nnm take one)
NO_BRANCH = {"simulate": "each run starts in the branch its initial state enters",
             "ride": "each run starts in the branch its initial state enters",
             "transmissibility": "its figure is the linearised twin's response, in which each "
                                 "piecewise damper is linear with the mean of its two branches' "
                                 "coefficients",
             "skeleton": "its figure is the backbone of the conservative twin, which has no "
                         "dampers; its orbits cross the stops' guards as they come"}


def _axes(grid):
    if not isinstance(grid, collections.abc.Mapping) or not grid:
        raise InputError("grid: expected {key: [values]}, key set.SECTION.KEY, ic.NAME, amp or "
                         "speed")
    axes = []
    for key, values in grid.items():
        if not isinstance(key, str) or not (key.startswith("set.") or key.startswith("ic.")
                                            or key in ("amp", "speed")):
            raise InputError(f"grid: unknown key {_check._show(key)}; allowed: set.SECTION.KEY, "
                             "ic.NAME, amp, speed")
        if isinstance(values, (str, bytes)) or not isinstance(values, collections.abc.Iterable):
            raise InputError(f"grid {key}: expected a sequence of numbers")
        vals = [_check.number(f"grid {key}", v) for v in values]
        if not vals:
            raise InputError(f"grid {key}: no values")
        axes.append((key, vals))
    return axes


def sweep(model, grid, job="simulate", t_end=None, threads=None, ic=None, dt_out=1e-3,
          integrator="auto", rtol=None, atol=None, t0=0.0, amp=0.05, nnm=1, order=7, tol=1e-3,
          branch=None, road=None, speed=None, as_array=False):
    """Runs `job` for every combination of grid values, as `jounce sweep --job JOB`.

    job: "simulate" (events, final_state_norm, max_abs_<coordinate>, steps, warnings),
    "settle" (the columns of `jounce sweep --job settle`), "ride" (aw, rms, vdv, peak, crest
    at the body's centre, max_working_space, max_load_ratio, max_off_fraction, warnings),
    "transmissibility" (peak_<coordinate>, peak_hz_<coordinate>: the linearised twin's peak
    |X / R| from a sine road on 0.1-50 Hz, and where), "skeleton" (f_linear_hz, f_hz at amp,
    relative_shift, floquet_max, n_unstable: NNM nnm's backbone by shooting) or "nnm"
    (frequency_hz, zeta, master, residual, drift, max_delta: NNM nnm of branch `branch`,
    default 0, to `order`, checked at amp over 10 periods). grid: {key: values}, key
    "set.SECTION.KEY" (a model value), "ic.NAME" (an initial state, SI), "amp" (the job
    parameter amp) or "speed" (the road's speed, m/s). Returns one dict per case in case
    order: case, the keys, status ("ok" or "failed"), the job's columns and error.
    t_end: required by simulate, settle and ride; refused by the other three, which take no
    time span. amp: settle's master amplitude, the skeleton's end, nnm's check (SI); nnm,
    order, tol: settle's and the skeleton's and nnm's. branch: settle's and nnm's, an int of
    any width (bit j = guard j; None: settle's lowest self-consistent branch, nnm's 0); the
    other jobs have none and refuse it. road, speed: every simulate, settle and ride case
    drives over this road, as jounce.simulate's road= and speed= (the model file's [road]
    without them; ride needs one). threads: the pool's size (default the number of CPUs).
    as_array=True: a NumPy structured array instead (None becomes NaN, or -1 for counts)."""
    model = _model(model)
    if not isinstance(job, str) or job not in JOBS:
        raise InputError(f"job={_check._show(job)}: unknown; allowed: {', '.join(JOBS)}")
    drive = drive_options(road, speed)
    if job not in ROAD_JOBS and (road is not None or speed is not None):
        raise InputError(f"road=: job={job} takes no road (it drives the model over none)")
    if job in NO_TIME_SPAN and t_end is not None:
        raise InputError(f"t_end: job={job} {NO_TIME_SPAN[job]}; drop it")
    if job in NO_BRANCH and branch is not None:
        raise InputError(f"branch={_check._show(branch)}: job={job} takes no branch "
                         f"({NO_BRANCH[job]}); drop it")
    axes = _axes(grid)
    if threads is None:
        threads = os.cpu_count() or 1
    threads = _check.integer("threads", threads, 1, 4096)
    opts = sim_options(t0 + 1.0 if job in NO_TIME_SPAN else t_end, t0, dt_out, integrator,
                       rtol, atol)
    base_ic = initial_state(model, ic)
    for key, _ in axes:
        if key.startswith("ic.") and key[3:] not in model.states:
            raise InputError(f"grid {key}: '{key[3:]}' names no state; the states are "
                             f"{', '.join(model.states)}")
    if job == "settle":
        settle_kw, settle_tol = settle_args(model, nnm, amp, order, None, tol, branch, t_end,
                                            dt_out, rtol, atol, integrator, t0, True)
    if job in NO_TIME_SPAN:
        fig = {"nnm": _check.integer("nnm", nnm, 1, 2 * len(model.coords)),
               "order": _check.integer("order", order, 1, 40),
               # the nnm job's branch, an int of any width (the C layer reads its bits)
               "branch": 0 if branch is None else _check.integer("branch", branch, 0, None),
               "integrator": opts["integrator"], "rtol": opts["rtol"], "atol": opts["atol"]}
    base_amp = settle_kw["amp"] if job == "settle" else _check.number("amp", amp, -1e3, 1e3)
    cases = list(itertools.product(*[vals for _, vals in axes]))

    def one_case(i):
        values = cases[i]
        row = {"case": i}
        row.update({key: v for (key, _), v in zip(axes, values)})
        swept = dict(zip([k for k, _ in axes], values))
        case_drive = drive if "speed" not in swept else (drive[0], swept["speed"], drive[2])
        a = swept.get("amp", base_amp)
        try:
            case_model = _case_model(model, axes, values)
            if job == "simulate":
                res = _simulate_case(case_model, axes, values, base_ic, opts, case_drive)
            elif job == "settle":
                res = _settle_row(run_settle(case_model, {**settle_kw, "amp": a}, settle_tol,
                                             case_drive))
            elif job == "ride":
                res = _ride_case(case_model, _case_ic(case_model, axes, values, base_ic), opts,
                                 case_drive)
            else:
                res = _figures_case(case_model, job, a, fig)
            row.update(status="ok", **res, error="")
        except (_jounce.Error, MemoryError) as e:
            row.update(status="failed", error=str(e), _kind=type(e))
        return row

    rows = _run_cases(one_case, len(cases), threads)
    ok = [r for r in rows if r["status"] == "ok"]
    if not ok and rows and all(r["_kind"] is InputError for r in rows):
        raise InputError(rows[0]["error"])  # wrong for every case: the inputs are wrong
    columns = _columns(model, job)
    for r in rows:
        r.pop("_kind", None)
        if r["status"] == "failed":
            for c in columns:
                r.setdefault(c, None)
            r["error"] = r.pop("error")  # keep "error" last, as the CSV
    return _structured(rows, [k for k, _ in axes], columns) if as_array else rows


def _run_cases(one_case, n, threads):
    """one_case(i) for i < n on a pool of `threads`, the rows in case order. An exception in
    the waiting thread (KeyboardInterrupt from Ctrl-C) drops the cases not yet started and
    is raised at once: the pool is not waited for."""
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=threads)
    try:
        futures = [pool.submit(one_case, i) for i in range(n)]
        rows = [f.result() for f in futures]
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()
    return rows


def _columns(model, job):
    if job == "simulate":
        return (["events", "final_state_norm"] + [f"max_abs_{c}" for c in model.coords] +
                ["steps", "warnings"])
    if job == "transmissibility":
        return [f"{p}_{c}" for c in model.coords for p in ("peak", "peak_hz")]
    return list({"settle": SETTLE_COLUMNS, "ride": RIDE_COLUMNS, "skeleton": SKELETON_COLUMNS,
                 "nnm": NNM_COLUMNS}[job])


def _case_model(model, axes, values):
    sets = [f"{key[4:]}={_value_text(key[4:], v)}" for (key, _), v in zip(axes, values)
            if key.startswith("set.")]
    if not sets:
        return model
    name, ini_text, source, linearized = model._spec
    return Model._load(name, ini_text, source, model._sets + sets, linearized)


def _case_ic(model, axes, values, base_ic):
    y0 = list(base_ic)
    for (key, _), v in zip(axes, values):
        if key.startswith("ic."):
            y0[model.states.index(key[3:])] = v
    return y0


def _simulate_case(model, axes, values, base_ic, opts, drive):
    y0 = _case_ic(model, axes, values, base_ic)
    arrays, stats, _ = run(model, y0, opts, keep=False, drive=drive)
    y = stats["final_state"]
    res = {"events": stats["events"], "final_state_norm": math.sqrt(float(np.dot(y, y)))}
    res.update({f"max_abs_{c}": float(m) for c, m in zip(model.coords, arrays["max_abs"])})
    res["steps"] = stats["steps"]
    res["warnings"] = len(stats["warnings"])
    return res


def _ride_case(model, y0, opts, drive):
    """jounce ride's figures at the body's centre, the largest working space over the
    suspensions and the worst tyre (jn_ride_run's report, as the command line's ride job)."""
    d = _jounce.ride(model._c, y0, **opts, at_x=0.0, at_y=0.0, road=drive[0], speed=drive[1])
    res = {k: d["comfort"][k] for k in ("aw", "rms", "vdv", "peak", "crest")}
    res["max_working_space"] = max([s["working_space"] for s in d["suspensions"]], default=0.0)
    res["max_load_ratio"] = max([t["rms_ratio"] for t in d["tyres"]], default=0.0)
    res["max_off_fraction"] = max([t["off_fraction"] for t in d["tyres"]], default=0.0)
    res["warnings"] = len(d["warnings"])
    return res


def _figures_case(model, job, amp, fig):
    d = _jounce.figures(model._c, job, amp=amp, **fig)
    if job == "transmissibility":
        res = {}
        for c, p, hz in zip(model.coords, d["peak"], d["peak_hz"]):
            res[f"peak_{c}"], res[f"peak_hz_{c}"] = float(p), float(hz)
        return res
    if job == "nnm":
        d["master"] = model.coords[d["master"]]
        return {k: d[k] for k in NNM_COLUMNS}
    return {k: d[k] for k in SKELETON_COLUMNS}


def _settle_row(s):
    su = s.summary
    return {"initial_branch": s.initial_branch, "n_consistent": len(s.consistent_branches),
            "n_switches": su["n_switches"], "first_switch_t": su["first_switch_t"],
            "first_tau": su["first_tau"], "mean_tau": su["mean_tau"],
            "n_settled": su["n_settled"],
            "delta_after_first_switch": su["delta_after_first_switch"],
            "max_relative_residual": s.max_relative_residual,
            "reliable": int(s.series_check["reliable"]), "warnings": len(s.warnings)}


_INT_COLUMNS = {"case", "events", "steps", "initial_branch", "n_consistent", "n_switches",
                "n_settled", "reliable", "warnings", "n_unstable"}


def _structured(rows, keys, columns):
    names = ["case"] + keys + ["status"] + columns + ["error"]
    # a branch of a model of more than 63 dampers does not fit i8: that column holds Python ints
    wide = {n for n in _INT_COLUMNS
            if any(isinstance(r.get(n), int) and not -2**63 <= r[n] < 2**63 for r in rows)}
    dtype = [(n, "O" if n in wide or n in ("status", "error", "master") else
              "i8" if n in _INT_COLUMNS else "f8") for n in names]

    def conv(n, v):
        if v is None:
            return -1 if n in _INT_COLUMNS else math.nan
        return v

    return np.array([tuple(conv(n, r.get(n)) for n in names) for r in rows], dtype=dtype)

"""jounce.sweep: families of runs on threads, the same cases and result columns as
`jounce sweep`.

The cases are the Cartesian product of the swept values (the last key fastest). Each case
loads its own model with the swept `set.` overrides and runs with its own initial state in its
own context; the C calls release the GIL, so the cases run in parallel on a thread pool, and
the rows come back in case order whatever the number of threads. A failed case is a row with
status "failed" and the message; it never stops the sweep.
"""
import collections.abc
import concurrent.futures
import itertools
import math
import os

import numpy as np

from . import _check, _jounce
from ._analysis import settle
from ._model import Model, _value_text
from ._run import _model, initial_state, drive_options, run, sim_options

InputError = _jounce.InputError

SIMULATE_COLUMNS = ("events", "final_state_norm", "max_abs_*", "steps", "warnings")
SETTLE_COLUMNS = ("initial_branch", "n_consistent", "n_switches", "first_switch_t", "first_tau",
                  "mean_tau", "n_settled", "delta_after_first_switch", "max_relative_residual",
                  "reliable", "warnings")


def _axes(grid):
    if not isinstance(grid, collections.abc.Mapping) or not grid:
        raise InputError("grid: expected {key: [values]}, key set.SECTION.KEY, ic.NAME or amp")
    axes = []
    for key, values in grid.items():
        if not isinstance(key, str) or not (key.startswith("set.") or key.startswith("ic.")
                                            or key == "amp"):
            raise InputError(f"grid: unknown key {_check._show(key)}; allowed: set.SECTION.KEY, "
                             "ic.NAME, amp")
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
    """Runs `job` ("simulate" or "settle") for every combination of grid values.

    grid: {key: values}, key "set.SECTION.KEY" (a model value), "ic.NAME" (an initial state,
    SI) or "amp" (settle's amplitude). Returns one dict per case in case order: case, the
    keys, status ("ok" or "failed"), the job's results (simulate: events, final_state_norm,
    max_abs_<coordinate>, steps, warnings (how many the run gave); settle: the columns of
    `jounce sweep --job settle`) and error.
    road, speed: every simulate case drives over this road, as jounce.simulate's road= and
    speed= (the model file's [road] without them).
    as_array=True: a NumPy structured array instead (None becomes NaN, or -1 for counts)."""
    model = _model(model)
    if not isinstance(job, str) or job not in ("simulate", "settle"):
        raise InputError(f"job={_check._show(job)}: unknown; allowed: simulate, settle")
    drive = drive_options(road, speed)
    if job == "settle" and (road is not None or speed is not None):
        raise InputError("road=: settle sweeps on a road are not there yet in the Python "
                         "binding (jounce sweep --job settle --road has them)")
    axes = _axes(grid)
    if threads is None:
        threads = os.cpu_count() or 1
    threads = _check.integer("threads", threads, 1, 4096)
    opts = sim_options(t_end, t0, dt_out, integrator, rtol, atol)
    base_ic = initial_state(model, ic)
    for key, _ in axes:
        if key.startswith("ic.") and key[3:] not in model.states:
            raise InputError(f"grid {key}: '{key[3:]}' names no state; the states are "
                             f"{', '.join(model.states)}")
    if job == "settle":
        settle_kw = {"nnm": nnm, "order": order, "tol": tol, "branch": branch, "t_end": t_end,
                     "dt_out": dt_out, "rtol": rtol, "atol": atol, "integrator": integrator,
                     "t0": t0}
    cases = list(itertools.product(*[vals for _, vals in axes]))

    def one_case(i):
        values = cases[i]
        row = {"case": i}
        row.update({key: v for (key, _), v in zip(axes, values)})
        try:
            case_model = _case_model(model, axes, values)
            if job == "simulate":
                res = _simulate_case(case_model, axes, values, base_ic, opts, drive)
            else:
                a = dict(zip([k for k, _ in axes], values)).get("amp", amp)
                res = _settle_row(settle(case_model, amp=a, **settle_kw))
            row.update(status="ok", **res, error="")
        except (_jounce.Error, MemoryError) as e:
            row.update(status="failed", error=str(e), _kind=type(e))
        return row

    with concurrent.futures.ThreadPoolExecutor(max_workers=threads) as pool:
        rows = list(pool.map(one_case, range(len(cases))))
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


def _columns(model, job):
    if job == "settle":
        return list(SETTLE_COLUMNS)
    return (["events", "final_state_norm"] + [f"max_abs_{c}" for c in model.coords] +
            ["steps", "warnings"])


def _case_model(model, axes, values):
    sets = [f"{key[4:]}={_value_text(key[4:], v)}" for (key, _), v in zip(axes, values)
            if key.startswith("set.")]
    if not sets:
        return model
    name, ini_text, source, linearized = model._spec
    return Model._load(name, ini_text, source, model._sets + sets, linearized)


def _simulate_case(model, axes, values, base_ic, opts, drive):
    y0 = list(base_ic)
    for (key, _), v in zip(axes, values):
        if key.startswith("ic."):
            y0[model.states.index(key[3:])] = v
    arrays, stats, _ = run(model, y0, opts, keep=False, drive=drive)
    y = stats["final_state"]
    res = {"events": stats["events"], "final_state_norm": math.sqrt(float(np.dot(y, y)))}
    res.update({f"max_abs_{c}": float(m) for c, m in zip(model.coords, arrays["max_abs"])})
    res["steps"] = stats["steps"]
    res["warnings"] = len(stats["warnings"])
    return res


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
                "n_settled", "reliable", "warnings"}


def _structured(rows, keys, columns):
    names = ["case"] + keys + ["status"] + columns + ["error"]
    dtype = [(n, "i8" if n in _INT_COLUMNS else "O" if n in ("status", "error") else "f8")
             for n in names]

    def conv(n, v):
        if v is None:
            return -1 if n in _INT_COLUMNS else math.nan
        return v

    return np.array([tuple(conv(n, r.get(n)) for n in names) for r in rows], dtype=dtype)

"""jounce.simulate and what it returns.

simulate() checks and converts its arguments (initial state by name with the command line's
units, tolerances and grid in the command line's ranges), runs the C simulator with the GIL
released, and wraps the NumPy arrays it returns: a Result with the trajectory on the output
grid plus a row at every switch (the CLI's trajectory CSV), the event log with one row per
fired guard (the events CSV), and the solver's counters.
"""
import collections
import math
import threading
import warnings

import numpy as np

from . import _check, _jounce
from ._model import Model

InputError = _jounce.InputError

class RunWarning(UserWarning):
    """A run's own diagnostics doubt an answer that still came out (the command line's
    `jounce: warning:` lines): tolerances outside the documented range, a fixed step beyond
    a branch's stability limit, energy rising in a passive model."""


# Output rows: the grid, or the state at a switch (after it, in the new branch).
GRID, EVENT = 0, 1
# The most output rows a run may ask for (t_end - t0) / dt_out: a typo must not fill memory.
MAX_POINTS = 50_000_000

Event = collections.namedtuple("Event", "t guard direction from_branch to_branch")


class Events:
    """The event log: one entry per guard that fired (simultaneous guards share one t).

    Arrays: t (s), guard (names), guard_index, direction (+1 rising, -1 falling),
    from_branch, to_branch (branch masks before and after the switch)."""

    def __init__(self, t, guard_index, direction, from_branch, to_branch, guard_names):
        self.t = t
        self.guard_index = guard_index
        self.direction = direction
        self.from_branch = from_branch
        self.to_branch = to_branch
        self._names = guard_names

    @property
    def guard(self):
        """The guard names, one per entry (an object array)."""
        if not len(self.guard_index):
            return np.array([], dtype=object)
        return self._names[self.guard_index]

    def __len__(self):
        return len(self.t)

    def __getitem__(self, i):
        return Event(float(self.t[i]), self._names[self.guard_index[i]], int(self.direction[i]),
                     int(self.from_branch[i]), int(self.to_branch[i]))

    def __iter__(self):
        return (self[i] for i in range(len(self)))

    def to_pandas(self):
        import pandas  # optional: only this method needs it

        return pandas.DataFrame({"t": self.t, "guard": self.guard,
                                 "direction": np.where(self.direction > 0, "rising", "falling"),
                                 "from": self.from_branch, "to": self.to_branch})

    def __repr__(self):
        lines = [f"Events({len(self)} guard crossings)"]
        show = range(len(self)) if len(self) <= 20 else list(range(10)) + list(
            range(len(self) - 5, len(self)))
        last = -1
        for i in show:
            if i != last + 1:
                lines.append("  ...")
            e = self[i]
            lines.append(f"  t={e.t:.9f} {e.guard} {'rising' if e.direction > 0 else 'falling'}"
                         f" {e.from_branch}->{e.to_branch}")
            last = i
        return "\n".join(lines)


class Result:
    """One run: t (n,), y (n, columns), columns (names), branch (n,), kind (n,: 0 grid point,
    1 switch), events, stats (solver counters, initial/final branch, final_state), stopped
    (the callback ended the run), warnings (the run's diagnostics, also issued as
    jounce.RunWarning). result["z"] is a column by name."""

    def __init__(self, model, t, y, columns, branch, kind, events, stats, stopped):
        self.model = model
        self.t, self.y, self.columns = t, y, list(columns)
        self.branch, self.kind = branch, kind
        self.events, self.stats, self.stopped = events, stats, stopped
        self.warnings = list(stats["warnings"])

    def __getitem__(self, name):
        try:
            return self.y[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"{name!r}: the columns are {', '.join(self.columns)}") from None

    @property
    def final_state(self):
        """The state at the end of the run, {name: value} over every state."""
        return dict(zip(self.model.states, self.stats["final_state"].tolist()))

    def to_pandas(self):
        """A DataFrame t, <columns>, mode (needs pandas, which jounce does not require)."""
        import pandas

        df = pandas.DataFrame(self.y, columns=self.columns)
        df.insert(0, "t", self.t)
        df["mode"] = self.branch
        return df

    def __repr__(self):
        return (f"<jounce.Result {self.model.name}: {len(self.t)} rows x {len(self.columns)} "
                f"columns, t = {self.t[0] if len(self.t) else math.nan:g} .. "
                f"{self.stats['t_final']:g} s, {self.stats['events']} switches, "
                f"{self.stats['steps']} steps>")


def _model(model):
    if not isinstance(model, Model):
        raise InputError(f"model={_check._show(model)}: expected a jounce.Model")
    return model


def initial_state(model, ic):
    """The initial state: None (zeros), {name: value} (value SI, or a string with a unit of
    that state's quantity as --ic takes it: "100mm", "6deg", "0.2m/s"), or a sequence of every
    state's value."""
    states = model._c.states
    y0 = [0.0] * len(states)
    if ic is None:
        return y0
    if isinstance(ic, collections.abc.Mapping):
        for name, value in ic.items():
            if not isinstance(name, str) or name not in states:
                raise InputError(f"ic {_check._show(name)}: names no state; the states are "
                                 f"{', '.join(states)}")
            if isinstance(value, str):
                if "\0" in value:
                    raise InputError(f"ic {name}: contains a NUL character")
                v = model._c.quantity(states.index(name), value, f"ic {name}={value}")
            else:
                v = _check.number(f"ic {name}", value)
            y0[states.index(name)] = v
        return y0
    if isinstance(ic, (str, bytes)) or not hasattr(ic, "__len__"):
        raise InputError(f"ic={_check._show(ic)}: expected {{name: value}} or a sequence of "
                         f"{len(states)} numbers")
    if len(ic) != len(states):
        raise InputError(f"ic: expected {len(states)} values ({', '.join(states)}), got {len(ic)}")
    return [_check.number(f"ic {states[i]}", v) for i, v in enumerate(ic)]


_DEFAULTS = _jounce.sim_defaults()
_INTEGRATORS = tuple(_jounce.integrators())


def sim_options(t_end, t0=0.0, dt_out=1e-3, integrator="auto", rtol=None, atol=None,
                max_steps=None, zeno_events=None, zeno_window=None, h_fixed=None):
    """The run options, each checked in the command line's range."""
    d = _DEFAULTS
    if t_end is None:
        raise InputError("t_end is required (the end time, s)")
    o = {"t0": _check.number("t0", t0, -1e12, 1e12),
         "t_end": _check.number("t_end", t_end, -1e12, 1e12),
         "dt_out": _check.number("dt_out", d["dt_out"] if dt_out is None else dt_out, 0, 1e12)}
    if not o["t_end"] > o["t0"]:
        raise InputError(f"t_end {o['t_end']:g} must be after t0 {o['t0']:g}")
    if o["dt_out"] > 0 and (o["t_end"] - o["t0"]) / o["dt_out"] > MAX_POINTS:
        raise InputError(f"dt_out={o['dt_out']:g}: more than {MAX_POINTS} output points over "
                         f"t0 .. t_end; use a coarser grid, or dt_out=0 for the end points")
    name = _check.text("integrator", integrator)
    if name not in _INTEGRATORS:
        raise InputError(f"integrator {name}: unknown; allowed: {', '.join(_INTEGRATORS)}")
    o["integrator"] = name
    # a default needs no check; a given value is checked in the command line's range
    o["rtol"] = d["rtol"] if rtol is None else _check.number("rtol", rtol, 1e-14, 0.1)
    o["atol"] = d["atol"] if atol is None else _check.number("atol", atol, 1e-300, 1.0)
    o["max_steps"] = (d["max_steps"] if max_steps is None else
                      _check.integer("max_steps", max_steps, 1, 10**12))
    o["zeno_events"] = (d["zeno_events"] if zeno_events is None else
                        _check.integer("zeno_events", zeno_events, 1, 10**9))
    o["zeno_window"] = (d["zeno_window"] if zeno_window is None else
                        _check.number("zeno_window", zeno_window, 0, 1e12))
    o["h_fixed"] = (d["h_fixed"] if h_fixed is None else
                    _check.number("h_fixed", h_fixed, 1e-12, 1e12))
    return o


# Runners (a simulator per model and options, reused run after run) kept per thread: a thread
# runs one at a time, so a runner never serves two threads; the few most recent are kept.
_local = threading.local()
NO_DRIVE = ((), math.nan, ())  # no road= (the model file's [road], if any), no force=
_RUNNERS_PER_THREAD = 8


def run(model, y0, opts, callback=None, keep=True, drive=NO_DRIVE):
    """One run of the C simulator on a runner of this thread for (model, opts, drive), drive
    the (road, speed, force) of drive_options()."""
    cache = getattr(_local, "runners", None)
    if cache is None:
        cache = _local.runners = collections.OrderedDict()
    key = (model._c, tuple(opts.items()), drive)
    runner = cache.get(key)
    if runner is None or runner.busy:  # busy: a callback running simulate() again
        runner = _jounce.runner(model._c, **opts, road=drive[0], speed=drive[1],
                                force=drive[2])
        if key not in cache:
            cache[key] = runner
            if len(cache) > _RUNNERS_PER_THREAD:
                cache.popitem(last=False)
    else:
        cache.move_to_end(key)
    return _jounce.simulate(runner, y0, callback=callback, keep=keep)


def specs(name, value, what):
    """None (), one spec str, or a sequence of them, as a tuple; `what` says what one is."""
    if value is None:
        return ()
    if isinstance(value, str):
        return (_check.text(name, value),)
    if isinstance(value, collections.abc.Iterable) and not isinstance(value, (bytes, dict)):
        out = tuple(value)
        if out and all(isinstance(p, str) for p in out):
            for p in out:
                _check.text(name, p)
            return out
    raise InputError(f"{name}={_check._show(value)}: expected {what} or a sequence of them, at "
                     f"least one")


def drive_options(road, speed, force=None):
    """(road specs, speed, force specs) for the C layer from road=, speed= and force=, checked
    as the command line checks --road, --speed and --force: road None (the model file's [road],
    if it has one), one spec "KIND:KEY=VALUE,..." or a sequence of them (profiles add up;
    docs/road.md); speed None (the model file's road.speed), m/s, or a string with a velocity
    unit or kmh ("36kmh"); force None, or one or more "mass=NAME,amplitude=F,frequency=f"."""
    rd = specs("road", road, "a spec KIND:KEY=VALUE,...")
    fs = specs("force", force, "a spec mass=NAME,amplitude=F,frequency=f[,phase=P]")
    if speed is None:
        return (rd, math.nan, fs)
    if isinstance(speed, str):
        v = _jounce.parse_speed(speed) if "\0" not in speed else None
    else:
        v = None if isinstance(speed, bool) else _check.number("speed", speed)
    if v is None or not v >= 0:
        raise InputError(f"speed={_check._show(speed)}: expected a speed >= 0 in m/s, or with "
                         f"kmh")
    return (rd, v, fs)


def simulate(model, ic=None, t_end=None, dt_out=1e-3, road=None, speed=None, force=None,
             outputs=None, integrator="auto", rtol=None, atol=None, t0=0.0, max_steps=None,
             zeno_events=None, zeno_window=None, h_fixed=None, callback=None):
    """Integrates `model` from t0 to t_end with every damper switch located.

    ic: {state: value} (SI, or "100mm", "6deg"), a sequence of every state, or None (rest).
    dt_out: output grid spacing, s (0: only t0 and t_end). outputs: state names to keep (and
    "energy"), default every state.
    road: a road profile "KIND:KEY=VALUE,..." as `jounce simulate --road` takes it (a bump
    "half-sine:height=70mm,length=0.5,at=1", "iso8608:class=C,length=200,seed=3", ...;
    docs/road.md) or a list of them (they add up); None: the model file's [road], if any.
    speed: m/s, or a string such as "36kmh" (None: the model file's road.speed); profiles in
    distance need one. force: a harmonic force "mass=NAME,amplitude=F,frequency=f[,phase=P]"
    (N, Hz, rad) as --force takes it, or a list of them. integrator: "auto" (the library
    default: DOP853, handed
    over to BDF + KLU where the run turns stiff) or any name of
    jounce.integrators(). rtol, atol: default 1e-10, 1e-12.
    callback(t, y, branch, event): called at every grid point (event None) and every switch
    (event a list of (guard, direction, from, to)); return True to stop the run there (the
    result then has stopped=True); an exception it raises propagates.
    Raises InputError for bad input, SolverError when the integrator fails or chatters."""
    model = _model(model)
    drive = drive_options(road, speed, force)
    o = sim_options(t_end, t0, dt_out, integrator, rtol, atol, max_steps, zeno_events,
                    zeno_window, h_fixed)
    y0 = initial_state(model, ic)
    columns, energy = _outputs(model, outputs)
    if callback is not None and not callable(callback):
        raise InputError(f"callback={_check._show(callback)}: expected a callable or None")
    arrays, stats, stopped = run(model, y0, o, callback=callback, drive=drive)
    for w in stats["warnings"]:
        warnings.warn(w, RunWarning, stacklevel=2)
    y = arrays["y"]
    if columns is not None:
        idx = [model.states.index(c) for c in columns if c != "energy"]
        sel = y[:, idx]
        if energy:
            e = model.energy(y[:, :2 * len(model.coords)])
            sel = np.insert(sel, columns.index("energy"), e, axis=1)
        y = sel
    events = Events(arrays["event_t"], arrays["event_guard"], arrays["event_dir"],
                    arrays["event_from"], arrays["event_to"], model._guard_array)
    return Result(model, arrays["t"], y, columns or model._c.states, arrays["branch"],
                  arrays["kind"], events, stats, stopped)


def _outputs(model, outputs):
    if outputs is None:
        return None, False
    if isinstance(outputs, str) or not isinstance(outputs, collections.abc.Iterable):
        raise InputError(f"outputs={_check._show(outputs)}: expected a list of state names")
    cols = []
    for c in outputs:
        if not isinstance(c, str) or (c not in model.states and c != "energy"):
            raise InputError(f"outputs: {_check._show(c)} names no state; the states are "
                             f"{', '.join(model.states)} (and energy)")
        cols.append(c)
    if not cols or len(set(cols)) != len(cols):
        raise InputError("outputs: expected distinct state names, at least one")
    return cols, "energy" in cols


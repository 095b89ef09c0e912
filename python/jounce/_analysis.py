"""jounce.modes, jounce.nnm and jounce.settle: the analyses of the library as Python objects.

Numbering follows the command line: modes and NNMs are 1-based, numbered by increasing
|lambda| in their branch; branches are damper masks. Coordinates are returned by name.
"""
import math

import numpy as np

from . import _check, _jounce
from ._run import _model, drive_options, sim_options

InputError = _jounce.InputError


class Modes:
    """Linear modes: omega (rad/s), frequency_hz, damping_ratio, eigenvalue (complex),
    oscillatory, dominant (coordinate names), shapes (modes x coordinates, complex for damped
    modes), pairs [(mode_a, mode_b, ratio, detuning)] with 1-based mode numbers."""

    def __init__(self, model, d):
        self.coords = model.coords
        self.damped, self.branch = bool(d["damped"]), d["branch"]
        self.omega, self.frequency_hz = d["omega"], d["frequency_hz"]
        self.damping_ratio = d["damping_ratio"]
        self.eigenvalue = d["lambda_re"] + 1j * d["lambda_im"]
        self.oscillatory = d["oscillatory"].astype(bool)
        self.dominant = [self.coords[i] for i in d["dominant"]]
        self.shapes = d["shape_re"] + 1j * d["shape_im"] if self.damped else d["shape_re"]
        self.pairs = [(a + 1, b + 1, r, det) for a, b, r, det in d["pairs"]]

    def __len__(self):
        return len(self.omega)

    def shape(self, mode):
        """{coordinate: component} of mode `mode` (1-based)."""
        return dict(zip(self.coords, self.shapes[_check.integer("mode", mode, 1, len(self)) - 1]))

    def __repr__(self):
        f = ", ".join(f"{x:.4g}" for x in self.frequency_hz)
        kind = ("damped" if self.damped else "undamped") + (
            f", branch {self.branch}" if self.branch >= 0 else "")
        return f"<jounce.Modes {kind}: {len(self)} modes, {f} Hz>"


def modes(model, damped=False, branch=0):
    """Linear modes of `model` (as `jounce modes`); damped=True: of damper branch `branch`; a
    branch that holds a rigid stop or stuck dry friction: the modes of the constrained system
    there, damped or not (as `jounce modes --branch B`; an int of any width, bit j = guard j)."""
    model = _model(model)
    if not isinstance(damped, (bool, int)) or isinstance(damped, int) and damped not in (0, 1):
        raise InputError(f"damped={_check._show(damped)}: expected True or False")
    branch = _check.integer("branch", branch, 0, None)
    return Modes(model, _jounce.modes(model._c, bool(damped), branch))


def _coord(model, name, what):
    if name is None:
        return -1
    name = _check.text(what, name)
    if name not in model.coords:
        raise InputError(f"{what} {name}: not a coordinate; the coordinates are "
                         f"{', '.join(model.coords)}")
    return model.coords.index(name)


class NNM:
    """A nonlinear normal mode: the state on the manifold as power series in the masters.

    exps (terms x 2 dim ints: powers of u, v [, u2, v2]), coef (2 ndof x terms: row c is
    state component c, positions then velocities), slaves {name: (X, Y)} coefficient vectors
    over the terms, omega, frequency_hz, damping_ratio, eigenvalue, degrees (conditioning).
    evaluate(u, v) is the state on the manifold."""

    def __init__(self, model, c):
        self._c = c
        info = c.info()
        self.states, self.coords = model.states, model.coords
        self.ndof, self.dim, self.order, self.branch = (info["ndof"], info["dim"], info["order"],
                                                       info["branch"])
        self.number = info["numbers"][0]
        self.numbers = info["numbers"]
        self.masters = [self.coords[i] for i in info["masters"]]
        self.master = self.masters[0]
        self.omega = info["omega"][0]
        self.frequency_hz = self.omega / (2 * math.pi)
        self.eigenvalue = info["lambda"][0]
        self.damping_ratio = -self.eigenvalue.real / self.omega
        self.linear_residual = info["linear_residual"]
        self.exps = c.exps()
        self.coef = c.coef()
        self.degrees = c.degrees()
        self.slaves = {name: (self.coef[i], self.coef[self.ndof + i])
                       for i, name in enumerate(self.coords) if name not in self.masters}

    def _rows(self, cols, *args):
        try:
            arrs = np.broadcast_arrays(*[np.asarray(a, dtype=float) for a in args])
        except (TypeError, ValueError, OverflowError):
            raise InputError("the master values must be numbers or arrays of numbers") from None
        shape = arrs[0].shape
        w = np.stack([a.ravel() for a in arrs], axis=1) if arrs[0].size else np.zeros((0, cols))
        if not np.all(np.isfinite(w)):
            raise InputError("the master values must be finite numbers")
        return w, shape

    def evaluate(self, u, v, u2=None, v2=None):
        """The state [x, x'] on the manifold at masters (u, v) (and (u2, v2) for a pair):
        scalars give 2 ndof values, arrays (broadcast) give shape (..., 2 ndof)."""
        args = (u, v) if self.dim == 1 else (u, v, u2, v2)
        if self.dim == 2 and (u2 is None or v2 is None):
            raise InputError("evaluate: a pair manifold needs u, v, u2, v2")
        w, shape = self._rows(2 * self.dim, *args)
        return self._c.evaluate(w).reshape(shape + (2 * self.ndof,))

    def deviation(self, y):
        """delta (design notes) of states y (..., 2 ndof) from the manifold."""
        try:
            y = np.asarray(y, dtype=float)
        except (TypeError, ValueError, OverflowError):
            raise InputError("deviation: expected states as an array of numbers") from None
        if y.shape[-1:] != (2 * self.ndof,) or not np.all(np.isfinite(y)):
            raise InputError(f"deviation: expected finite states of {2 * self.ndof} values")
        return self._c.deviation(y.reshape(-1, 2 * self.ndof)).reshape(y.shape[:-1])

    def residual(self, u, v, u2=None, v2=None):
        """The invariance residual of eq. (3.3) at the masters, (..., 2 ndof)."""
        args = (u, v) if self.dim == 1 else (u, v, u2, v2)
        w, shape = self._rows(2 * self.dim, *args)
        return self._c.residual(w).reshape(shape + (2 * self.ndof,))

    def master_rate(self, u, v, u2=None, v2=None):
        """The reduced dynamics (u', v'[, u2', v2']) on the manifold, (..., 2 dim)."""
        args = (u, v) if self.dim == 1 else (u, v, u2, v2)
        w, shape = self._rows(2 * self.dim, *args)
        return self._c.master_rate(w).reshape(shape + (2 * self.dim,))

    def __repr__(self):
        return (f"<jounce.NNM {self.number} of branch {self.branch}, master {self.master}, "
                f"order {self.order}, {self.frequency_hz:.6g} Hz, {len(self.exps)} terms>")


def nnm(model, nnm=1, branch=0, master=None, order=7, pair=None, master2=None):
    """NNM `nnm` of damper branch `branch` to total degree `order` (as `jounce nnm`); master:
    the master coordinate (default the one dominating the linear mode); pair: a second NNM
    number for the 4-D manifold of two modes (master2 its master)."""
    model = _model(model)
    number = _check.integer("nnm", nnm, 1, 2 * len(model.coords))
    branch = _check.integer("branch", branch, 0, None)
    order = _check.integer("order", order, 1, 40)
    m1 = _coord(model, master, "master")
    n2 = 0 if pair is None else _check.integer("pair", pair, 1, 2 * len(model.coords))
    m2 = _coord(model, master2, "master2")
    return NNM(model, _jounce.nnm(model._c, branch, number, m1, order, n2, m2))


def nnm_master_name(model, number):
    """The coordinate that dominates linear mode `number` of branch 0 (the default master)."""
    md = modes(model, damped=True, branch=0)
    if number > len(md):
        raise InputError(f"nnm {number}: the model has {len(md)} modes")
    return md.dominant[number - 1]


class Settle:
    """The time-to-settle analysis (as `jounce settle`): start (the segment from t0),
    switches (one dict per switch: t, from, to, delta_after, tau (None when delta does not
    stay below tol), t_next, next ("switch" or "end"), delta_before_next, delta_max,
    amp_max), summary (n_switches, first_tau, mean_tau, n_settled, delta_after_first_switch),
    consistent_branches, initial_branch, t_end, series_check (reliable, per-branch residuals),
    steps, nnms_computed, warnings (the run's diagnostics, as `jounce settle` prints them)."""

    def __init__(self, model, d, tol):
        segs = d["segments"]
        for s in segs:
            s["next"] = "switch" if s.pop("next_is_switch") else "end"
        self.master = model.coords[d["master"]]
        self.consistent_branches = d["consistent"]
        self.initial_branch, self.t_end = d["initial_branch"], d["t_end"]
        self.start = segs[0] if segs else None
        self.switches = segs[1:]
        self.tol = tol
        taus = [s["tau"] for s in self.switches if s["tau"] is not None]
        first = self.switches[0] if self.switches else None
        self.summary = {"n_switches": len(self.switches),
                        "first_switch_t": first["t"] if first else None,
                        "first_tau": first["tau"] if first else None,
                        "mean_tau": sum(taus) / len(taus) if taus else None,
                        "n_settled": len(taus),
                        "delta_after_first_switch": first["delta_after"] if first else None}
        self.series_check = {"reliable": d["reliable"], "branches": d["residuals"]}
        self.max_relative_residual = max([r["relative_residual"] for r in d["residuals"]],
                                         default=0.0)
        self.steps, self.events, self.nnms_computed = d["steps"], d["events"], d["nnms_computed"]
        self.wall_time = d["wall_time"]
        self.warnings = list(d["warnings"])

    def __repr__(self):
        s = self.summary
        return (f"<jounce.Settle from branch {self.initial_branch}: {s['n_switches']} switches, "
                f"{s['n_settled']} settled, mean tau {s['mean_tau']}>")


def settle(model, nnm=1, amp=0.05, order=7, master=None, tol=1e-3, branch=None, t_end=None,
           dt_out=1e-3, rtol=None, atol=None, integrator="auto", t0=0.0, refine=True, road=None,
           speed=None):
    """Starts `model` on NNM `nnm` at master amplitude `amp` (u = amp, v = 0; SI or a string
    with mm/cm/deg), runs it with every switch located and measures how far each switch throws
    the motion off the new branch's NNM and how long it takes to settle (tol on delta).
    t_end None: five periods of the NNM; branch None: the lowest self-consistent branch.
    road, speed: the run drives over this road, as simulate's road= and speed= and as `jounce
    sweep --job settle --road` (None: no road; the model file's [road] is not used, as
    `jounce settle` does not use it)."""
    model = _model(model)
    if road is None:
        if speed is not None:
            raise InputError(f"speed={_check._show(speed)}: only with road")
        drive = None
    else:
        drive = drive_options(road, speed)
    kw, tol = settle_args(model, nnm, amp, order, master, tol, branch, t_end, dt_out, rtol,
                          atol, integrator, t0, refine)
    return run_settle(model, kw, tol, drive)


def run_settle(model, kw, tol, drive):
    """The analysis of settle_args' keywords, on drive's road (None: no road; drive_options'
    () road: the model file's [road])."""
    road = {} if drive is None else {"road": drive[0], "speed": drive[1]}
    return Settle(model, _jounce.settle(model._c, **kw, **road), tol)


def settle_args(model, nnm, amp, order, master, tol, branch, t_end, dt_out, rtol, atol,
                integrator, t0, refine):
    """settle()'s arguments checked, as the keywords of _jounce.settle, and tol."""
    number = _check.integer("nnm", nnm, 1, 2 * len(model.coords))
    m_index = _coord(model, master, "master")
    if isinstance(amp, str):
        if "\0" in amp:
            raise InputError("amp: contains a NUL character")
        # the unit of the master: the given one, else the one that dominates the mode
        i = m_index if m_index >= 0 else model.coords.index(
            nnm_master_name(model, number))
        a = model._c.quantity(i, amp, f"amp={amp}")
    else:
        a = _check.number("amp", amp)
    order = _check.integer("order", order, 1, 40)
    tol = _check.number("tol", tol, 1e-300, 1e300)
    if not tol > 0:
        raise InputError(f"tol={tol:g}: must be > 0")
    b = -1 if branch is None else _check.integer("branch", branch, 0, None)
    t0v = _check.number("t0", t0, -1e12, 1e12)
    o = sim_options(t0v + 1.0 if t_end is None else t_end, t0v, dt_out, integrator, rtol, atol)
    kw = dict(nnm=number, order=order, master=m_index, amp=a, tol=tol, branch=b,
              refine=1 if refine else 0, t0=o["t0"],
              t_end=o["t0"] if t_end is None else o["t_end"], dt_out=o["dt_out"],
              rtol=o["rtol"], atol=o["atol"], integrator=o["integrator"],
              max_steps=o["max_steps"], zeno_events=o["zeno_events"],
              zeno_window=o["zeno_window"])
    return kw, tol

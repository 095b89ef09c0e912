"""jounce.ride and jounce.frc: a model driven over a road, and its forced periodic response.

ride() is `jounce ride`: the model over its road (road=, or the model file's [road]) and the
figures of the run, ISO 2631-1 comfort at a body point, the working space of every
suspension and the road holding of every tyre, with the sampled acceleration. frc() is
`jounce frc`: periodic orbits under a sine road or a harmonic force, continued in the
forcing frequency or amplitude, with stability, Floquet multipliers and bifurcations, as
arrays. Both check their arguments as the command line checks its options, with its messages
(the option's keyword in place of --option), and run with the GIL released.
"""
import math
import numbers
import warnings

from . import _check, _jounce
from ._run import RunWarning, _model, drive_options, initial_state, sim_options

InputError = _jounce.InputError


class Ride:
    """The figures of `jounce ride --json`: samples, dt, at, comfort (rms, aw, vdv, peak,
    crest, duration), suspensions (name, min, max, working_space per suspension), tyres (name,
    static_load, min_load, rms_ratio, off_fraction per tyre), warnings; and the samples t, a
    (the body point's vertical acceleration, m/s^2) and a_w (the same weighted by Wk), with
    the solver's counters in stats."""

    def __init__(self, model, at, d):
        self.model = model
        self.at = at
        for k in ("samples", "dt", "comfort", "suspensions", "tyres", "warnings", "t", "a",
                  "a_w", "stats"):
            setattr(self, k, d[k])

    def __repr__(self):
        c = self.comfort
        return (f"<jounce.Ride {self.model.name}: {self.samples} samples, a_w {c['aw']:.4g} "
                f"m/s^2, VDV {c['vdv']:.4g} m/s^1.75>")


def _point(at):
    if isinstance(at, (str, bytes)) or not hasattr(at, "__len__") or len(at) != 2:
        raise InputError(f"at={_check._show(at)}: expected (x, y) in m (e.g. at=(1.2, 0.5))")
    return tuple(_check.number("at", v, -1e6, 1e6) for v in at)


def ride(model, road=None, speed=None, t_end=None, ic=None, t0=0.0, dt_out=1e-3, at=(0.0, 0.0),
         integrator="auto", rtol=None, atol=None, max_steps=None, zeno_events=None,
         zeno_window=None, h_fixed=None):
    """Drives `model` over the road (as `jounce ride`) and returns its ride figures, a Ride.

    road, speed: as simulate's (None: the model file's [road] and road.speed; a run without
    any road is refused). at: the body point (x m ahead of, y m left of the centre of gravity;
    full car only, else (0, 0)). The samples are the dt_out grid from t0 to t_end; ic and the
    solver options are simulate's. Raises InputError for bad input, SolverError when the
    integrator fails."""
    model = _model(model)
    rd, sp, _ = drive_options(road, speed)
    o = sim_options(t_end, t0, dt_out, integrator, rtol, atol, max_steps, zeno_events,
                    zeno_window, h_fixed)
    x, y = _point(at)
    y0 = initial_state(model, ic)
    d = _jounce.ride(model._c, y0, **o, at_x=x, at_y=y, road=rd, speed=sp)
    for w in d["warnings"]:
        warnings.warn(w, RunWarning, stacklevel=2)
    return Ride(model, (x, y), d)


class Frc:
    """A frequency-response curve (as `jounce frc --json`): per point frequency_hz,
    forcing_amplitude, amplitude (the measure of the state `coordinate`), stable (bool),
    floquet_max (NaN for the linear method), and per point and state peak_to_peak, y0 (the
    orbit at t = 0) and multipliers (complex, by decreasing modulus; NaN for the linear
    method, and beyond the first two for the ROM), arrays of shape (points,) and (points,
    states); bifurcations (kind, frequency_hz, forcing_amplitude, amplitude, after_point per
    bifurcation); stop (why the curve ended early, "" when it reached the end); method,
    forcing, parameter, measure, period, states. With method "rom" the arrays are the forced
    ROM's curve (its points are the full state lifted from the manifolds), `shooting` is the
    full model's shooting curve (a Frc, method "shooting") and `rom_error` the ROM's error
    against it (the JSON's "rom" object: stop, nnm, order, points_compared,
    worst_relative_error, worst_at, worst_relative_error_resonance, worst_resonance_at; None
    where no point was compared); otherwise both are None."""

    def __init__(self, meta, d, shooting=None, rom_error=None):
        for k, v in meta.items():
            setattr(self, k, v)
        for k in ("frequency_hz", "forcing_amplitude", "amplitude", "stable", "floquet_max",
                  "peak_to_peak", "y0", "multipliers", "bifurcations", "stop"):
            setattr(self, k, d[k])
        self.shooting, self.rom_error = shooting, rom_error

    def __len__(self):
        return len(self.frequency_hz)

    def __repr__(self):
        n = len(self)
        i = int(self.amplitude.argmax()) if n else 0
        peak = f", peak {self.amplitude[i]:.4g} at {self.frequency_hz[i]:.4g} Hz" if n else ""
        return (f"<jounce.Frc {self.method}, {self.forcing}: {n} points, "
                f"{int(n - self.stable.sum())} unstable, {len(self.bifurcations)} "
                f"bifurcations{peak}>")


def _range(name, value):
    """One number, or two (a range) from a sequence: (x0, x1, two)."""
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        x = _check.number(name, value)
        return x, x, False
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 2:
        raise InputError(f"{name}={_check._show(value)}: expected a number or a range "
                         f"(from, to)")
    x0, x1 = (_check.number(name, v) for v in value)
    return x0, x1, True


def _road_amplitude(spec):
    """--road sine:amplitude=A: the amplitude in m, with the command line's messages."""
    prefix = "sine:amplitude="
    spec = _check.text("road", spec)
    if not spec.startswith(prefix) or "," in spec[len(prefix):]:
        raise InputError(f"road {spec}: frc takes sine:amplitude=A (the frequency comes from "
                         f"freq)")
    a = _jounce.parse_length(spec[len(prefix):])
    if a is None:
        raise InputError(f"road {spec}: amplitude: not a length (m, mm, cm)")
    return a


def frc(model, road=None, force=None, freq=None, amp=None, speed=None, period=1, coord=None,
        measure="ptp", method="shooting", points=None, ds_max=None, integrator="auto",
        rtol=None, atol=None, nnm=None, order=None):
    """The forced response of `model` (as `jounce frc`): a Frc.

    road: "sine:amplitude=A" (A in m, or "5mm"), r = A sin(2 pi f t) under every road element;
    or force: "mass=NAME,amplitude=F", a force F sin(2 pi f t) (N) on coordinate NAME.
    freq=(f0, f1) continues the frequency (Hz) at the forcing's amplitude; freq=f with
    amp=(a0, a1) continues the amplitude at frequency f. speed (with road): each wheel sees
    the sine offset / speed later (None: in phase). period: orbits of period k / f. coord: the
    state measured (default the first coordinate); measure "ptp" or "rms". method "shooting"
    (default), "linear" (the linearised twin's exact response on `points` frequencies,
    default 400) or "rom" (the forced single-mode ROM on the branch manifolds of NNM `nnm`,
    default 1, to series order `order`, default 7, with the shooting curve and the ROM's
    error against it: Frc.shooting, Frc.rom_error); points is the shooting curve's most
    points (default 3000), ds_max its largest step. integrator "auto" (DOP853 here) or a name
    of jounce.integrators()."""
    model = _model(model)
    if (road is None) == (force is None):
        raise InputError("give one of road=\"sine:amplitude=A\" and force=SPEC")
    if speed is not None and road is None:
        raise InputError(f"speed={_check._show(speed)}: only with road")
    if freq is None:
        raise InputError("freq is required")
    if not isinstance(measure, str) or measure not in ("ptp", "rms"):
        raise InputError(f"measure={_check._show(measure)}: allowed ptp, rms")
    if not isinstance(method, str) or method not in ("shooting", "linear", "rom"):
        raise InputError(f"method={_check._show(method)}: allowed shooting, linear, rom")
    if (nnm is not None or order is not None) and method != "rom":
        raise InputError("nnm and order need method='rom'")
    rom_nnm = 1 if nnm is None else _check.integer("nnm", nnm, 1, 1000)
    rom_order = 7 if order is None else _check.integer("order", order, 1, 40)
    period = _check.integer("period", period, 1, 1000)
    n_points = 0 if points is None else _check.integer("points", points, 2, 1000000)
    ds = 0.0 if ds_max is None else _check.number("ds_max", ds_max, 1e-6, 10)
    o = sim_options(1.0, 0.0, None, integrator, rtol, atol)
    sp = 0.0
    if speed is not None:
        sp = _jounce.parse_speed(speed) if isinstance(speed, str) and "\0" not in speed else (
            None if isinstance(speed, (bool, str)) else _check.number("speed", speed))
        if sp is None or not sp > 0:
            raise InputError(f"speed={_check._show(speed)}: expected a speed > 0 in m/s, or "
                             f"with kmh")
    amplitude = _road_amplitude(road) if road is not None else 0.0
    force = None if force is None else _check.text("force", force)
    f0, f1, two_f = _range("freq", freq)
    a0, a1, two_a = (math.nan, math.nan, False) if amp is None else _range("amp", amp)
    if not min(f0, f1) > 0 or (two_f and f0 == f1):
        raise InputError(f"freq={_check._show(freq)}: frequencies must be positive and the "
                         f"ends differ")
    if two_f == two_a:
        raise InputError(f"freq={_check._show(freq)} with amp={_check._show(amp)}: continue "
                         f"one of them, not both" if two_f else
                         f"freq={_check._show(freq)}: give a range (f0, f1), or amp=(a0, a1) "
                         f"at this frequency")
    if two_a and a0 == a1:
        raise InputError(f"amp={_check._show(amp)}: the ends must differ")
    ci = 0
    if coord is not None:
        name = _check.text("coord", coord)
        if name not in model.states:
            raise InputError(f"coord {name}: the model has no state of that name")
        ci = model.states.index(name)
    by_freq = two_f
    d = _jounce.frc(model._c, force=force, amplitude=amplitude, speed=sp, by_freq=by_freq,
                    x0=f0 if by_freq else a0, x1=f1 if by_freq else a1, fixed=f0,
                    linear=method == "linear", period=period, coord=ci, rms=measure == "rms",
                    points=n_points, ds_max=ds, rtol=o["rtol"], atol=o["atol"],
                    integrator=None if o["integrator"] == "auto" else o["integrator"],
                    rom=method == "rom", nnm=rom_nnm, order=rom_order)
    meta = {"model": model, "method": method, "forcing": "road" if road is not None else "force",
            "parameter": "frequency" if by_freq else "amplitude",
            "coordinate": model.states[ci], "measure": measure, "period": period,
            "states": model.states}
    if method != "rom":
        return Frc(meta, d)
    shooting = Frc({**meta, "method": "shooting"}, d)
    return Frc(meta, d["rom"], shooting, d["rom_error"])

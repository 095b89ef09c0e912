"""jounce.sweep's jobs ride, transmissibility, skeleton, nnm and settle on a road: each against
what does not come from jounce (the linear quarter car's transmissibility and its steady
response to a sine road in closed form; the soft stop's backbone and the symmetric chain's NNM
in closed form, from tests/peer/sweep_modes.py; a road that arrives after the run changes
nothing and one within it does), and each equal to `jounce sweep`'s CSV for the same cases (a
consistency check: both call the same library functions). Ctrl-C stops a sweep at once, and
the GIL is released while its cases run."""
import csv
import math
import os
import signal
import sys
import threading

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import jounce
from jounce import _sweep

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tests", "peer"))
import sweep_modes  # noqa: E402

M, m, KT, K, C = 592.25, 108.5, 258000.0, 55000.0, 1500.0  # body, wheel, tyre, spring, damper
LINEAR = f"""[model]
type = quarter-car
[body]
mass = {M}
[wheel]
mass = {m}
[tyre]
stiffness = {KT}
[spring]
law = linear
k1 = {K}
[damper]
law = linear
c = {C}
"""


def response(f, k=K):
    """(X1, X2) / R of the linear quarter car (k the spring) under the road R e^{i w t}."""
    w = 2 * np.pi * f
    Z = np.array([[-w * w * M + 1j * w * C + k, -1j * w * C - k],
                  [-1j * w * C - k, -w * w * m + 1j * w * C + k + KT]])
    return np.linalg.solve(Z, np.array([0, KT], dtype=complex))


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def as_cli(h, v):
    if v is None:
        return ""
    if isinstance(v, (int, str)):
        return str(v)
    six = h in ("max_relative_residual", "residual", "drift", "max_delta")
    return ("%.6g" if six else "%.12g") % v


STOP_ARGS = ["--sweep", "set.element.s.stop_k1=50,400", "--sweep", "amp=0.005,0.04"]
STOP_GRID = {"set.element.s.stop_k1": [50, 400], "amp": [0.005, 0.04]}
ROAD = ("iso8608:class=C,length=100,seed=3", 20)
CLI_CASES = [
    ("transmissibility", "linear.ini", ["--sweep", "set.spring.k1=40000,60000"],
     {"grid": {"set.spring.k1": [40000, 60000]}}),
    ("skeleton", "stop.ini", STOP_ARGS, {"grid": STOP_GRID}),
    ("nnm", "chain.ini", ["--nnm", 1, "--order", 7, "--sweep", "amp=0.1,0.6"],
     {"grid": {"amp": [0.1, 0.6]}, "nnm": 1, "order": 7}),
    ("ride", "quarter-car-pwl", ["--road", ROAD[0], "--speed", ROAD[1], "--t-end", 2, "--sweep",
                                 "set.damper.c1_rebound=2000,4000", "--sweep", "speed=15,25"],
     {"grid": {"set.damper.c1_rebound": [2000, 4000], "speed": [15, 25]}, "road": ROAD[0],
      "speed": ROAD[1], "t_end": 2}),
    ("settle", "quarter-car-pwl", ["--road", "step:height=1cm,at=0.5", "--speed", 3, "--t-end",
                                   1.5, "--sweep", "amp=0.02,0.05"],
     {"grid": {"amp": [0.02, 0.05]}, "road": "step:height=1cm,at=0.5", "speed": 3,
      "t_end": 1.5}),
]


@pytest.fixture
def models(tmp_path):
    files = {"linear.ini": LINEAR, "stop.ini": sweep_modes.STOP,
             "chain.ini": sweep_modes.CHAIN % (3.0, 3.0)}
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    return lambda name: (str(tmp_path / name) if name in files else name,
                         jounce.Model.from_ini(files[name]) if name in files else
                         jounce.Model.preset(name))


@pytest.mark.parametrize("job,model,args,kw", CLI_CASES, ids=[c[0] for c in CLI_CASES])
def test_jobs_as_the_cli(tmp_path, cli, models, job, model, args, kw):
    path, mdl = models(model)
    out = tmp_path / "s.csv"
    cli("sweep", "--job", job, "--model", path, *args, "--threads", 2, "--quiet", "--out", out)
    rows = read_csv(out)
    mine = jounce.sweep(mdl, job=job, threads=2, **kw)
    assert rows[0] == list(mine[0].keys()) and len(rows) - 1 == len(mine) > 1
    for row, r in zip(rows[1:], mine):
        assert r["status"] == "ok", r["error"]
        assert row == [as_cli(h, r[h]) for h in rows[0]]
    arr = jounce.sweep(mdl, job=job, threads=1, as_array=True, **kw)
    assert list(arr.dtype.names) == rows[0] and len(arr) == len(mine)


def test_transmissibility_closed_form():
    """Each coordinate's peak |X / R| and its frequency, over two spring rates, against the
    2x2 complex solve of the linear quarter car maximised by SciPy (Brent on log f)."""
    rows = jounce.sweep(jounce.Model.from_ini(LINEAR), {"set.spring.k1": [40000, 60000]},
                        job="transmissibility")
    fs = np.geomspace(0.1, 50, 4000)
    for r in rows:
        k = r["set.spring.k1"]
        for i, name in enumerate(("x1", "x2")):
            H = [abs(response(f, k)[i]) for f in fs]
            b = int(np.argmax(H))
            best = minimize_scalar(lambda x: -abs(response(math.exp(x), k)[i]),
                                   bracket=(math.log(fs[b - 1]), math.log(fs[b]),
                                            math.log(fs[b + 1])), tol=1e-12)
            peak, hz = -best.fun, math.exp(best.x)
            assert r[f"peak_{name}"] == pytest.approx(peak, rel=1e-10), (k, name)
            assert r[f"peak_hz_{name}"] == pytest.approx(hz, rel=1e-5), (k, name)
    assert rows[0]["peak_x1"] != pytest.approx(rows[1]["peak_x1"], rel=1e-3)


def test_skeleton_and_nnm_closed_forms():
    """The soft stop's backbone frequency (sweep_modes.stop_hz: harmonic pieces joined at the
    gap) and the chain's in-phase NNM (frequency sqrt(k / m) / 2 pi, damping ratio
    c / 2 sqrt(k m), invariance residual at rounding)."""
    rows = jounce.sweep(jounce.Model.from_ini(sweep_modes.STOP), STOP_GRID, job="skeleton")
    w0 = math.sqrt(sweep_modes.K / sweep_modes.M)
    for r in rows:
        want = sweep_modes.stop_hz(r["set.element.s.stop_k1"], r["amp"])
        assert r["status"] == "ok" and r["f_hz"] == pytest.approx(want, rel=1e-8)
        assert r["f_linear_hz"] == pytest.approx(w0 / (2 * math.pi), rel=1e-12)
        assert r["relative_shift"] == pytest.approx(r["f_hz"] / r["f_linear_hz"] - 1, abs=1e-12)
    assert rows[-1]["relative_shift"] > 0.05  # the stop does stiffen the 4 cm orbit
    for c in (0.5, 3.0):
        rows = jounce.sweep(jounce.Model.from_ini(sweep_modes.CHAIN % (c, c)),
                            {"amp": [0.1, 0.6]}, job="nnm", nnm=1, order=7)
        for r in rows:
            assert r["frequency_hz"] == pytest.approx(math.sqrt(40 / 3) / (2 * math.pi),
                                                      rel=1e-10)
            assert r["zeta"] == pytest.approx(c / (2 * math.sqrt(40 * 3)), abs=1e-10)
            assert r["master"] == "a" and r["residual"] <= 1e-12 * r["amp"]


def test_ride_sine_road_closed_form():
    """The linear quarter car started on its steady orbit under a sine road (y0 = Im Y, the
    closed form's complex amplitudes) stays on it, so over whole periods the body's
    acceleration has rms w^2 |X1| A / sqrt 2, the working space is |X1 - X2| A and the tyre's
    rms dynamic load over its static load (M + m) g is KT |1 - X2| A / sqrt 2 / ((M + m) g)
    (g = 9.81, the model's default); two road amplitudes. (peak and crest are of the weighted
    acceleration, whose filter starts from rest: only crest = peak / aw is checked.)"""
    f, T = 1.5, 10.0
    w = 2 * np.pi * f
    X = response(f)
    V = 1j * w * X
    for A in (0.005, 0.02):
        y0 = [(A * X[0]).imag, (A * X[1]).imag, (A * V[0]).imag, (A * V[1]).imag]
        row, = jounce.sweep(jounce.Model.from_ini(LINEAR), {"ic.x1": [y0[0]]}, job="ride",
                            ic=y0, road=f"sine:amplitude={A},frequency={f}", speed=10,
                            t_end=T, dt_out=1e-3)
        assert row["status"] == "ok", row["error"]
        acc = w * w * abs(X[0]) * A
        assert row["rms"] == pytest.approx(acc / math.sqrt(2), rel=2e-4)
        assert row["max_working_space"] == pytest.approx(abs(X[0] - X[1]) * A, rel=1e-4)
        load = KT * abs(1 - X[1]) * A / math.sqrt(2)  # the tyre's dynamic load, rms
        assert row["max_load_ratio"] == pytest.approx(load / ((M + m) * 9.81), rel=2e-4)
        assert row["crest"] == pytest.approx(row["peak"] / row["aw"], rel=1e-12)
        one = jounce.ride(jounce.Model.from_ini(LINEAR), ic=y0, t_end=T,
                          road=f"sine:amplitude={A},frequency={f}", speed=10)
        assert row["aw"] == one.comfort["aw"] and row["vdv"] == one.comfort["vdv"]


def test_settle_road_arrives_or_not():
    """A step the wheel meets after the run's end changes no settle figure against the same
    sweep with no road at all; a step met during the run changes them."""
    q = jounce.Model.preset("quarter-car-pwl")
    grid = {"amp": [0.02, 0.05]}
    flat = jounce.sweep(q, grid, job="settle", t_end=1.5)
    late = jounce.sweep(q, grid, job="settle", t_end=1.5, road="step:height=1cm,at=30",
                        speed=3)
    early = jounce.sweep(q, grid, job="settle", t_end=1.5, road="step:height=3cm,at=0.3",
                         speed=3)
    assert late == flat and all(r["status"] == "ok" for r in early)
    assert [r["n_switches"] for r in early] != [r["n_switches"] for r in flat]


def test_sweep_job_errors():
    q = jounce.Model.preset("quarter-car-pwl")
    for job in ("transmissibility", "skeleton", "nnm"):
        with pytest.raises(jounce.InputError, match=f"t_end: job={job} .*; drop it"):
            jounce.sweep(q, {"amp": [0.01]}, job=job, t_end=1)
        with pytest.raises(jounce.InputError, match="takes no road"):
            jounce.sweep(q, {"amp": [0.01]}, job=job, road="step:height=1cm,at=1", speed=3)
    with pytest.raises(jounce.InputError, match="allowed: simulate, settle, ride, "
                                                "transmissibility, skeleton, nnm"):
        jounce.sweep(q, {"amp": [0.01]}, job="frc")
    with pytest.raises(jounce.InputError, match="ride: no road"):
        jounce.sweep(q, {"amp": [0.01]}, job="ride", t_end=1)
    with pytest.raises(jounce.InputError, match="t_end is required"):
        jounce.sweep(q, {"amp": [0.01]}, job="ride", road=ROAD[0], speed=20)
    net = jounce.Model.from_ini(sweep_modes.STOP)
    with pytest.raises(jounce.InputError, match="no element on the road"):
        jounce.sweep(net, {"amp": [0.01]}, job="transmissibility")


def test_ctrl_c_stops_a_sweep(monkeypatch):
    """SIGINT while the main thread waits for a sweep's cases raises KeyboardInterrupt there
    and drops the cases not yet started: of 40 long cases on one thread, the few that had
    started finish and the rest never run."""
    model = jounce.Model.preset("quarter-car-pwl")
    started, count = threading.Event(), []
    real = _sweep._simulate_case

    def counted(*args):
        count.append(1)
        started.set()
        return real(*args)

    monkeypatch.setattr(_sweep, "_simulate_case", counted)

    def interrupt():
        started.wait()
        os.kill(os.getpid(), signal.SIGINT)

    t = threading.Thread(target=interrupt)
    t.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            jounce.sweep(model, {"ic.x1": [0.01 * (1 + i % 5) for i in range(40)]}, t_end=20,
                         threads=1)
    finally:
        t.join()
    for th in threading.enumerate():  # the pool's thread ends after its running case
        if th.name.startswith("ThreadPoolExecutor"):
            th.join()
    assert 1 <= len(count) < 40


def test_gil_released_during_sweep_jobs(ticks_during):
    """A pure-Python loop advances while another thread runs the C calls the new jobs make:
    the skeleton's and the transmissibility's figures, and settle on a road (ride's is
    jounce.ride's, test_forced.py). The calls are made directly: the sweep's own Python
    between them would wait out ticks_during's one-second switch interval."""
    from jounce import _jounce
    stop = jounce.Model.from_ini(sweep_modes.STOP)
    q = jounce.Model.preset("quarter-car-pwl")
    fig = {"nnm": 1, "branch": 0, "order": 7, "integrator": "auto", "rtol": 1e-10,
           "atol": 1e-12}
    kw, tol = _sweep.settle_args(q, 1, 0.05, 7, None, 1e-3, None, 200, 1e-3, None, None, "auto",
                                 0.0, True)
    for call in (lambda: _jounce.figures(stop._c, "skeleton", amp=0.04, **fig),
                 lambda: _jounce.figures(q._c, "transmissibility", amp=0.04, **fig),
                 lambda: _jounce.settle(q._c, **kw, road=("step:height=3cm,at=0.3",),
                                        speed=3.0)):
        r, ticks = ticks_during(call)
        assert r is not None and ticks > 10000, (call, ticks)

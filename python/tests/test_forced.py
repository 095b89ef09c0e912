"""jounce.ride and jounce.frc: every number equals the command line's `jounce ride --json` and
`jounce frc --json` (and --out CSV, which has the peak-to-peak and orbit columns) for the same
run; independently of the CLI, a linear model's shooting curve is its linearised twin's exact
response and its Floquet multipliers are exp(lambda T) of its damped eigenvalues; bad
arguments raise InputError with the CLI's message; the GIL is released during both."""
import csv
import json
import math
import os
import sys

import numpy as np
import pytest

import jounce
from test_cli_match import js, jsd

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tests", "peer"))
import frc_rom  # noqa: E402
import sweep_modes  # noqa: E402

ISO = "iso8608:class=C,length=200,seed=3"
BUMP = "half-sine:height=70mm,length=0.5,at=1"


@pytest.mark.parametrize("preset,args,kw", [
    ("full-car-pwl", ["--road", ISO, "--speed", 20, "--t-end", 4],
     {"road": ISO, "speed": 20, "t_end": 4}),
    ("full-car-pwl", ["--road", BUMP, "--road", "step:height=1cm,at=2,track=right", "--speed",
                      "54kmh", "--t-end", 3, "--at", "1.2,0.5", "--dt-out", 0.002, "--ic",
                      "z=1cm"],
     {"road": [BUMP, "step:height=1cm,at=2,track=right"], "speed": "54kmh", "t_end": 3,
      "at": (1.2, 0.5), "dt_out": 0.002, "ic": {"z": "1cm"}}),
    ("quarter-car-pwc", ["--road", "iso8608:class=E,length=100,seed=11", "--speed", 25,
                         "--t-end", 3, "--rtol", 1e-8],
     {"road": "iso8608:class=E,length=100,seed=11", "speed": 25, "t_end": 3, "rtol": 1e-8}),
])
def test_ride_as_the_cli(tmp_path, cli, preset, args, kw):
    out = tmp_path / "ride.csv"
    cj = json.loads(cli("ride", "--model", preset, *args, "--json", "--out", out).stdout)
    r = jounce.ride(jounce.Model.preset(preset), **kw)
    assert cj["samples"] == r.samples and cj["dt"] == js(r.dt)
    assert cj["at"] == [js(v) for v in r.at]
    assert cj["comfort"] == jsd(r.comfort)
    assert cj["suspensions"] == [jsd(s) for s in r.suspensions] and r.suspensions
    assert cj["tyres"] == [jsd(t) for t in r.tyres] and r.tyres
    assert cj["warnings"] == r.warnings
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["t", "a", "a_w"] and len(rows) - 1 == r.samples == len(r.t)
    for row, t, a, aw in zip(rows[1:], r.t, r.a, r.a_w):
        assert row == ["%.15g" % t, "%.15g" % a, "%.15g" % aw]
    assert r.comfort["aw"] > 0.05  # the road does shake the body


def test_ride_on_the_model_files_road(tmp_path, cli):
    ini = tmp_path / "car.ini"
    ini.write_text(cli("show", "--model", "quarter-car-pwl").stdout +
                   "\n[road]\nspeed = 72kmh\nprofile = iso8608:class=D,length=150,seed=2\n")
    for args, kw in (([], {}), (["--speed", 10], {"speed": 10})):
        cj = json.loads(cli("ride", "--model", ini, "--t-end", 2, *args, "--json").stdout)
        r = jounce.ride(jounce.Model.from_file(ini), t_end=2, **kw)
        assert cj["comfort"] == jsd(r.comfort) and cj["tyres"] == [jsd(t) for t in r.tyres]


def frc_cli(cli, tmp_path, *args):
    out = tmp_path / "frc.csv"
    cj = json.loads(cli("frc", *args, "--json", "--out", out).stdout)
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    return cj, rows


FRC_CASES = [
    # the quarter car over a sine road, through its wheel-hop region: shooting with switches
    ("quarter-car-pwl", ["--road", "sine:amplitude=5mm", "--freq", "0.5:3"],
     {"road": "sine:amplitude=5mm", "freq": (0.5, 3)}),
    # a force on the body, RMS of the wheel's velocity, continued down in frequency
    ("quarter-car-pwc", ["--force", "mass=x1,amplitude=400", "--freq", "2.5:0.8", "--coord",
                         "x2_dot", "--measure", "rms", "--points", 60],
     {"force": "mass=x1,amplitude=400", "freq": [2.5, 0.8], "coord": "x2_dot",
      "measure": "rms", "points": 60}),
    # continued in the road amplitude at 1.2 Hz, the full car with the wheelbase delay
    ("full-car-pwl", ["--road", "sine:amplitude=1mm", "--freq", 1.2, "--amp", "0.001:0.01",
                      "--speed", 15, "--coord", "alpha", "--points", 12],
     {"road": "sine:amplitude=1mm", "freq": 1.2, "amp": (0.001, 0.01), "speed": 15,
      "coord": "alpha", "points": 12}),
    # the linearised twin's exact response
    ("full-car-pwl", ["--road", "sine:amplitude=1cm", "--freq", "0.5:15", "--method", "linear",
                      "--points", 50],
     {"road": "sine:amplitude=1cm", "freq": (0.5, 15), "method": "linear", "points": 50}),
]


@pytest.mark.parametrize("preset,args,kw", FRC_CASES)
def test_frc_as_the_cli(tmp_path, cli, preset, args, kw):
    cj, rows = frc_cli(cli, tmp_path, "--model", preset, *args)
    m = jounce.Model.preset(preset)
    c = jounce.frc(m, **kw)
    for k in ("method", "forcing", "parameter", "coordinate", "measure", "period", "stop"):
        assert cj[k] == getattr(c, k), k
    assert len(cj["points"]) == len(c) == len(rows) > 1
    for i, p in enumerate(cj["points"]):
        assert p["frequency_hz"] == js(c.frequency_hz[i])
        assert p["forcing_amplitude"] == js(c.forcing_amplitude[i])
        assert p["amplitude"] == js(c.amplitude[i])
        assert p["stable"] == bool(c.stable[i])
        assert p.get("floquet_max") == (None if c.method == "linear" else
                                        js(c.floquet_max[i]))
        row = rows[i]
        for k, name in enumerate(m.states):
            assert row[f"ptp_{name}"] == "%.17g" % c.peak_to_peak[i, k]
            if c.method != "linear":
                assert row[f"y0_{name}"] == "%.17g" % c.y0[i, k]
        if c.method != "linear":  # the largest |multiplier| is floquet_max
            assert abs(c.multipliers[i]).max() == pytest.approx(c.floquet_max[i], rel=1e-12)
    assert cj["bifurcations"] == [jsd(b) for b in c.bifurcations]


def test_frc_bifurcations_as_the_cli(tmp_path, cli):
    """A curve with folds (the stiffening quarter car driven hard): the bifurcations the CLI
    lists, kind and place, are the binding's."""
    args = ["--model", "quarter-car-pwc", "--force", "mass=x1,amplitude=3000", "--freq",
            "0.8:2.5", "--points", 400]
    cj, _ = frc_cli(cli, tmp_path, *args)
    c = jounce.frc(jounce.Model.preset("quarter-car-pwc"), force="mass=x1,amplitude=3000",
                   freq=(0.8, 2.5), points=400)
    assert cj["bifurcations"] == [jsd(b) for b in c.bifurcations]
    assert len(cj["points"]) == len(c)


def test_frc_linear_model_closed_forms():
    """Not from the CLI: for a linear model the shooting orbits are the exact steady response
    (method linear: one complex solve per frequency), and the Floquet multipliers of an orbit
    of period T are exp(lambda T) over the damped eigenvalues lambda."""
    m = jounce.Model.preset("quarter-car-linear")
    shoot = jounce.frc(m, road="sine:amplitude=1cm", freq=(0.5, 12), points=40, ds_max=0.05)
    lin = jounce.frc(m, road="sine:amplitude=1cm", freq=(0.5, 12), method="linear", points=3)
    assert len(shoot) > 10 and shoot.stable.all() and not shoot.bifurcations
    for i in range(len(shoot)):
        f = shoot.frequency_hz[i]
        one = jounce.frc(m, road="sine:amplitude=1cm", freq=(f, f + 1), method="linear",
                         points=2)
        assert np.allclose(shoot.peak_to_peak[i], one.peak_to_peak[0], rtol=1e-6, atol=1e-12)
    lam = jounce.modes(m, damped=True).eigenvalue
    lam = np.concatenate([lam, lam.conj()])
    for i in (0, len(shoot) // 2, len(shoot) - 1):
        T = 1 / shoot.frequency_hz[i]
        want = sorted(np.exp(lam * T), key=lambda z: (-abs(z), z.imag))
        got = sorted(shoot.multipliers[i], key=lambda z: (-abs(z), z.imag))
        assert np.allclose(got, want, rtol=1e-6, atol=1e-9)
    assert lin.frequency_hz[0] == 0.5 and lin.frequency_hz[-1] == 12


def test_frc_rom_closed_form():
    """Not from the CLI: the forced ROM on NNM 1 of tests/peer/frc_rom.py's cubic quarter car
    at a road amplitude of 0.1 mm is the body mode's share of the linear response (its closed
    form from NumPy's eigenvectors, frc_rom.ptp) to 1e-4 at every point for the body and the
    wheel; it is not the full linear response (more than 10% off somewhere: the comparison can
    fail); and its error against the shooting curve is what the curves say."""
    c = jounce.frc(jounce.Model.from_ini(frc_rom.MODEL), road="sine:amplitude=0.1mm",
                   freq=(0.5, 4), method="rom")
    assert c.method == "rom" and c.shooting.method == "shooting" and len(c) > 20
    single = full = 0.0
    for f, ptp in zip(c.frequency_hz, c.peak_to_peak):
        s, u = frc_rom.ptp(f, 1e-4, frc_rom.PAIR), frc_rom.ptp(f, 1e-4, range(4))
        single = max(single, *abs(ptp[:2] / s[:2] - 1))
        full = max(full, *abs(ptp[:2] / u[:2] - 1))
    assert single < 1e-4 and full > 0.1, (single, full)
    e = c.rom_error  # the worst of |rom / shooting - 1| over the ROM's points, recomputed
    sx, sa = c.shooting.frequency_hz, c.shooting.amplitude
    order = np.argsort(sx)
    rel = abs(c.amplitude / np.interp(c.frequency_hz, sx[order], sa[order]) - 1)
    assert e["points_compared"] == len(c) and e["worst_relative_error"] == pytest.approx(
        rel.max(), rel=1e-9) and e["worst_at"] == c.frequency_hz[rel.argmax()]
    assert e["nnm"] == 1 and e["order"] == 7 and e["stop"] == c.stop == ""
    assert np.isnan(c.multipliers[:, 2:]).all() and (abs(c.multipliers[:, :2]) < 1).all()


def test_frc_rom_as_the_cli(tmp_path, cli):
    """method='rom' gives the numbers of `jounce frc --method rom --json` and --out: the
    shooting points then the ROM's (the method field), and the "rom" error object."""
    args = ["--model", "quarter-car-pwl", "--road", "sine:amplitude=1mm", "--freq", "0.8:2.5",
            "--method", "rom", "--nnm", 1, "--order", 5, "--points", 80]
    cj, rows = frc_cli(cli, tmp_path, *args)
    c = jounce.frc(jounce.Model.preset("quarter-car-pwl"), road="sine:amplitude=1mm",
                   freq=(0.8, 2.5), method="rom", nnm=1, order=5, points=80)
    assert cj["method"] == c.method == "rom" and cj["stop"] == c.shooting.stop
    curves = [c.shooting] * len(c.shooting) + [c] * len(c)
    index = list(range(len(c.shooting))) + list(range(len(c)))
    assert len(cj["points"]) == len(rows) == len(curves) and len(c) > 10
    for p, row, k, i in zip(cj["points"], rows, curves, index):
        assert p["method"] == row["method"] == k.method
        assert p["frequency_hz"] == js(k.frequency_hz[i]) and p["amplitude"] == js(k.amplitude[i])
        assert p["stable"] == bool(k.stable[i]) and p["floquet_max"] == js(k.floquet_max[i])
        for j, name in enumerate(c.states):
            assert row[f"ptp_{name}"] == "%.17g" % k.peak_to_peak[i, j]
            assert row[f"y0_{name}"] == "%.17g" % k.y0[i, j]
    assert cj["rom"] == {k: js(v) for k, v in c.rom_error.items() if v is not None}
    assert cj["bifurcations"] == [{"method": "shooting", **jsd(b)} for b in
                                  c.shooting.bifurcations] + [{"method": "rom", **jsd(b)}
                                                              for b in c.bifurcations]


def cli_error(cli, *args):
    p = cli(*args, check=False)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("jounce: error: "), p.stderr
    return p.returncode, lines[0][len("jounce: error: "):]


def reason(msg):
    """The message without the option and its value, and without the pointer to --help."""
    return msg.replace(" (see jounce frc --help)", "").replace(
        " (see jounce ride --help)", "").split(": ", 1)[-1]


def test_ride_errors_as_the_cli(cli):
    q = jounce.Model.preset("quarter-car-pwl")
    for args, kw in (([], {}),
                     (["--road", "foo"], {"road": "foo"}),
                     (["--road", BUMP], {"road": BUMP}),
                     (["--speed", 3], {"speed": 3}),
                     (["--road", BUMP, "--speed", 3, "--at", "1,0"],
                      {"road": BUMP, "speed": 3, "at": (1, 0)})):
        code, msg = cli_error(cli, "ride", "--model", "quarter-car-pwl", "--t-end", 1, *args)
        with pytest.raises(jounce.InputError) as e:
            jounce.ride(q, t_end=1, **kw)
        assert code == 2
        want = msg.replace("--road", "road").replace("--speed", "speed").replace(
            "--at 1,0", "at=(1, 0)").replace("road SPEC", "road=SPEC").replace(
            "speed V", "speed=V")
        assert str(e.value) == want, kw
    with pytest.raises(jounce.InputError, match="t_end is required"):
        jounce.ride(q, road=BUMP, speed=3)
    for bad in ((1,), "1,0", (1, math.nan), None, (1e7, 0)):
        with pytest.raises(jounce.InputError, match="at"):
            jounce.ride(q, road=BUMP, speed=3, t_end=1, at=bad)


def test_frc_errors_as_the_cli(cli, tmp_path):
    q = jounce.Model.preset("quarter-car-pwl")
    road = ["--road", "sine:amplitude=5mm"]
    kroad = {"road": "sine:amplitude=5mm"}
    for args, kw in (
            (["--freq", "1:2"], {"freq": (1, 2)}),
            (road + ["--force", "mass=x1,amplitude=1", "--freq", "1:2"],
             {**kroad, "force": "mass=x1,amplitude=1", "freq": (1, 2)}),
            (["--force", "mass=x1,amplitude=1", "--speed", 3, "--freq", "1:2"],
             {"force": "mass=x1,amplitude=1", "speed": 3, "freq": (1, 2)}),
            (road, kroad),
            (road + ["--freq", "1:2", "--measure", "max"], {**kroad, "freq": (1, 2),
                                                          "measure": "max"}),
            (road + ["--freq", "1:2", "--method", "euler"], {**kroad, "freq": (1, 2),
                                                           "method": "euler"}),
            (["--road", "sine:amplitude=5mm,frequency=3", "--freq", "1:2"],
             {"road": "sine:amplitude=5mm,frequency=3", "freq": (1, 2)}),
            (["--road", "sine:amplitude=5deg", "--freq", "1:2"],
             {"road": "sine:amplitude=5deg", "freq": (1, 2)}),
            (["--road", "half-sine:height=1", "--freq", "1:2"],
             {"road": "half-sine:height=1", "freq": (1, 2)}),
            (["--force", "mass=x9,amplitude=1", "--freq", "1:2"],
             {"force": "mass=x9,amplitude=1", "freq": (1, 2)}),
            (["--force", "mass=x1", "--freq", "1:2"], {"force": "mass=x1", "freq": (1, 2)}),
            (["--force", "mass=x1,amplitude=1,phase=1", "--freq", "1:2"],
             {"force": "mass=x1,amplitude=1,phase=1", "freq": (1, 2)}),
            (["--force", "mass=x1,amplitude=1,colour=red", "--freq", "1:2"],
             {"force": "mass=x1,amplitude=1,colour=red", "freq": (1, 2)}),
            (road + ["--freq", "-1:2"], {**kroad, "freq": (-1, 2)}),
            (road + ["--freq", "2:2"], {**kroad, "freq": (2, 2)}),
            (road + ["--freq", 2], {**kroad, "freq": 2}),
            (road + ["--freq", "1:2", "--amp", "1:2"], {**kroad, "freq": (1, 2),
                                                      "amp": (1, 2)}),
            (road + ["--freq", 2, "--amp", "1:1"], {**kroad, "freq": 2, "amp": (1, 1)}),
            (road + ["--freq", "1:2", "--coord", "z"], {**kroad, "freq": (1, 2), "coord": "z"}),
            (road + ["--freq", "1:2", "--speed", 0], {**kroad, "freq": (1, 2), "speed": 0})):
        code, msg = cli_error(cli, "frc", "--model", "quarter-car-pwl", *args)
        with pytest.raises(jounce.InputError) as e:
            jounce.frc(q, **kw)
        assert code == 2 and reason(str(e.value)) == reason(msg).replace(
            "--", "").replace("F0:F1", "(f0, f1)").replace("amp A0:A1", "amp=(a0, a1)").replace(
            "road sine:amplitude=A and force SPEC", 'road="sine:amplitude=A" and force=SPEC'), kw
    # the ROM's options without the ROM, and a model the ROM refuses (a soft stop)
    code, msg = cli_error(cli, "frc", "--model", "quarter-car-pwl", *road, "--freq", "1:2",
                          "--nnm", 2)
    with pytest.raises(jounce.InputError) as e:
        jounce.frc(q, **kroad, freq=(1, 2), nnm=2)
    assert code == 2 and reason(msg) == "--nnm and --order need --method rom"
    assert str(e.value) == "nnm and order need method='rom'"
    stops = sweep_modes.CHAIN % (1.0, 1.0) + "gap_rebound = 0.01\nstop_k1 = 500\n"
    (tmp_path / "stops.ini").write_text(stops)
    code, msg = cli_error(cli, "frc", "--model", tmp_path / "stops.ini", "--force",
                          "mass=a,amplitude=1", "--freq", "0.5:1", "--method", "rom")
    with pytest.raises(jounce.InputError) as e:
        jounce.frc(jounce.Model.from_ini(stops), force="mass=a,amplitude=1", freq=(0.5, 1),
                   method="rom")
    assert code == 2 and str(e.value) == msg


def test_gil_released_during_ride_and_frc(ticks_during):
    """A pure-Python loop in the main thread advances while another thread runs ride() or
    frc() (conftest's ticks_during, as test_threads.py's test for simulate)."""
    q = jounce.Model.preset("quarter-car-pwc")
    for call in (lambda: jounce.ride(q, road=ISO, speed=20, t_end=60),
                 lambda: jounce.frc(q, force="mass=x1,amplitude=3000", freq=(0.8, 2.5))):
        r, ticks = ticks_during(call)
        assert r is not None and ticks > 10000

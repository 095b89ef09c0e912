"""Errors: InputError where the command line exits 2, SolverError where it exits 3, with the
same one-line message; and no crash on any bad input (the argument conversion fuzzed)."""
import itertools
import math
import pathlib
import random
import re

import numpy as np
import pytest

import jounce
from jounce import _jounce


def cli_error(cli, *args):
    p = cli(*args, check=False)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("jounce: error: "), p.stderr
    return p.returncode, lines[0][len("jounce: error: "):]


def test_library_messages_match_the_cli(tmp_path, cli):
    """Where the library words the message, binding and CLI say the same thing."""
    code, msg = cli_error(cli, "simulate", "--model", "full-car", "--set", "damper.c1=3",
                          "--t-end", 1)
    with pytest.raises(jounce.InputError) as e:
        jounce.Model.preset("full-car").set("damper.c1", 3)
    assert (code, str(e.value)) == (2, msg)

    code, msg = cli_error(cli, "simulate", "--model", "full-car-pwl", "--set",
                          "front.damper=foo", "--t-end", 1)
    with pytest.raises(jounce.InputError) as e:
        jounce.Model.preset("full-car-pwl").set("front.damper", "foo")
    assert (code, str(e.value)) == (2, msg)

    bad = tmp_path / "bad.ini"
    bad.write_text("[model]\ntype = quarter-car\n[body]\nmass = -3\n")
    code, msg = cli_error(cli, "simulate", "--model", bad, "--t-end", 1)
    with pytest.raises(jounce.InputError) as e:
        jounce.Model.from_file(bad)
    assert (code, str(e.value)) == (2, msg)

    missing = tmp_path / "none.ini"
    code, msg = cli_error(cli, "simulate", "--model", missing, "--t-end", 1)
    with pytest.raises(jounce.InputError) as e:
        jounce.Model.from_file(missing)
    assert (code, str(e.value)) == (2, msg)


def test_unit_messages_match_the_cli(cli):
    """Initial states with units: a suffix of the wrong quantity, or no number at all, give the
    CLI's message with "ic NAME=VALUE" for its "--ic NAME=VALUE"."""
    car = jounce.Model.preset("full-car")
    for name, value in (("beta", "100mm"), ("beta", "xx"), ("z", "6deg"), ("z_dot", "3mm"),
                        ("alpha_dot", "1m/s")):
        code, msg = cli_error(cli, "simulate", "--model", "full-car", "--ic",
                              f"{name}={value}", "--t-end", 1)
        with pytest.raises(jounce.InputError) as e:
            jounce.simulate(car, ic={name: value}, t_end=1)
        assert code == 2 and str(e.value) == msg.replace("--ic ", "ic ", 1)
    r = jounce.simulate(car, ic={"z_dot": "100mm/s", "beta": "1deg"}, t_end=0.01)
    assert np.isclose(r["z_dot"][0], 0.1, rtol=1e-15, atol=0)
    assert np.isclose(r["beta"][0], np.pi / 180, rtol=1e-15, atol=0)


def test_solver_failures_match_the_cli(cli):
    # too much work, and chattering (a switch at every step of a fixed step too coarse)
    for args, kw in ((["--max-steps", 3], {"max_steps": 3}),
                     (["--integrator", "rk4-fixed", "--h-fixed", 0.1, "--zeno-events", 4,
                       "--zeno-window", 1000],
                      {"integrator": "rk4-fixed", "h_fixed": 0.1, "zeno_events": 4,
                       "zeno_window": 1000})):
        code, msg = cli_error(cli, "simulate", "--model", "quarter-car-pwl", "--ic", "x1=0.05",
                              "--t-end", 3, *args)
        with pytest.raises(jounce.SolverError) as e:
            jounce.simulate(jounce.Model.preset("quarter-car-pwl"), ic={"x1": 0.05}, t_end=3,
                            **kw)
        assert (code, str(e.value)) == (3, msg)


def test_option_messages_name_the_keyword(cli):
    """Where the command line words the message around an option, the binding says the same
    with the keyword in place of the option ("--rtol 1: ..." is "rtol=1: ...")."""
    m = jounce.Model.preset("quarter-car-pwl")
    for opt, kw, value in (("--rtol", "rtol", 1), ("--atol", "atol", 2), ("--t-end", "t_end",
                                                                            1e13),
                           ("--dt-out", "dt_out", -1)):
        code, msg = cli_error(cli, "simulate", "--model", "quarter-car-pwl", "--t-end", 1,
                              opt, value)
        args = {"t_end": 1, kw: value}
        with pytest.raises(jounce.InputError) as e:
            jounce.simulate(m, **args)
        assert code == 2
        want = re.sub(rf"^{opt} ([^:]*):", lambda g: f"{kw}={value!r}:", msg)
        assert str(e.value) == want


# a network on the ground, with no element on the road (the model road.sh refuses too)
GROUND = (pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" /
          "ground_network.ini").read_text()


def test_road_messages_match_the_cli(tmp_path, cli):
    """road= and speed= say what --road and --speed say, with "road SPEC" for "--road SPEC"
    (the road's messages come from the library, which both share)."""
    bump = "half-sine:height=70mm,length=0.5,at=1"
    for model, args, kw in (
            ("full-car-pwl", ["--road", "foo"], {"road": "foo"}),
            ("full-car-pwl", ["--road", "half-sine:height=1"], {"road": "half-sine:height=1"}),
            ("full-car-pwl", ["--road", "iso8608:class=Z,length=100"],
             {"road": "iso8608:class=Z,length=100"}),
            ("full-car-pwl", ["--road", "file:path=/dev/zero"], {"road": "file:path=/dev/zero"}),
            ("full-car-pwl", ["--road", bump], {"road": bump}),
            ("full-car-pwl", ["--road", bump, "--speed", 0], {"road": bump, "speed": 0}),
            ("full-car-pwl", ["--road", "step:height=1cm,at=2", "--road", "ramp:height=1"],
             {"road": ["step:height=1cm,at=2", "ramp:height=1"], "speed": 3}),
            ("full-car-pwl", ["--speed", 10], {"speed": 10}),
            (GROUND, ["--road", bump, "--speed", "10kmh"], {"road": bump, "speed": "10kmh"})):
        if model == GROUND:
            model = tmp_path / "ground.ini"
            model.write_text(GROUND)
        code, msg = cli_error(cli, "simulate", "--model", model, "--t-end", 1, *args)
        m = jounce.Model.preset(model) if isinstance(model, str) else jounce.Model.from_file(
            model)
        with pytest.raises(jounce.InputError) as e:
            jounce.simulate(m, t_end=1, **kw)
        assert code == 2 and str(e.value) == re.sub(r"(^| )--(road|speed)", r"\1\2", msg), kw
    for bad in ("fast", "-3", "3 furlongs"):
        code, msg = cli_error(cli, "simulate", "--model", "full-car-pwl", "--t-end", 1,
                              "--road", bump, "--speed", bad)
        with pytest.raises(jounce.InputError) as e:
            jounce.simulate(jounce.Model.preset("full-car-pwl"), t_end=1, road=bump, speed=bad)
        # a usage error's pointer to --help is the command line's own
        want = msg.replace(f"--speed {bad}", f"speed={bad!r}").replace(
            " (see jounce simulate --help)", "")
        assert code == 2 and str(e.value) == want


def test_error_classes():
    assert issubclass(jounce.InputError, jounce.Error)
    assert issubclass(jounce.InputError, ValueError)
    assert issubclass(jounce.InputError, TypeError)
    assert issubclass(jounce.SolverError, jounce.Error)
    assert issubclass(jounce.SolverError, RuntimeError)
    with pytest.raises(jounce.InputError, match="only with road"):
        jounce.settle(jounce.Model.preset("quarter-car-pwl"), speed=3)
    with pytest.raises(jounce.InputError, match="t_end is required"):
        jounce.simulate(jounce.Model.preset("quarter-car-pwl"))
    with pytest.raises(jounce.InputError, match="names no state"):
        jounce.simulate(jounce.Model.preset("quarter-car-pwl"), ic={"z": 1}, t_end=1)
    with pytest.raises(jounce.InputError, match="unknown preset"):
        jounce.Model.preset("no-such-car")
    qc = jounce.Model.preset("quarter-car-pwl")
    for kw, msg in (({"t_end": math.nan}, "t_end=nan: not a finite number"),
                    ({"t_end": 10**400}, "t_end=1000"),
                    ({"t_end": True}, "t_end=True: not a finite number"),
                    ({"t_end": 0}, "t_end 0 must be after t0 0"),
                    ({"t_end": 1, "dt_out": 1e-12}, "dt_out=1e-12: more than 50000000 output "
                                                    "points"),
                    ({"t_end": 1, "ic": {"x1": "5 furlongs"}}, "ic x1=5 furlongs: '5 furlongs' "
                                                               "is not a finite number (a length"),
                    ({"t_end": 1, "ic": {"z": 1}}, "ic 'z': names no state; the states are "
                                                   "x1, x2, x1_dot, x2_dot"),
                    ({"t_end": 1, "integrator": "euler"}, "integrator euler: unknown")):
        with pytest.raises(jounce.InputError) as e:
            jounce.simulate(qc, **kw)
        assert str(e.value).startswith(msg), (kw, str(e.value))
    with pytest.raises(TypeError):
        jounce.Model()
    # a failed set() leaves the model as it was
    m = jounce.Model.preset("quarter-car-pwl").set("damper.c1_rebound", 3500)
    with pytest.raises(jounce.InputError):
        m.set("damper.c1_rebound", "lots")
    assert m.overrides == ["damper.c1_rebound=3500"]
    assert "c1_rebound = 3500" in m.ini()


JUNK = [None, math.nan, math.inf, -math.inf, 10**400, -10**400, 2**63, 2**64 + 1, -1, 0, -0.0,
        1e308, -1e308, 5e-324, True, False, b"bytes", bytearray(b"x"), "", "x", "\0", "1\0",
        "100mm", "nan", "inf", "1e999", " 1", [1, [2]], [[[]]], {"a": {}}, {"x1": None},
        {None: 1}, {1: 2}, (1,) * 100, object(), np.float64("nan"), np.array([1.0, np.nan]),
        np.int64(-5), np.array([[1, 2], [3, 4]]), np.zeros(0), 1j, lambda *a: None, range(-3),
        "x1=0.05", "../../etc/passwd", "/dev/zero", "a" * 5000, -2**31, 2**31, 4.5, -0.5,
        float("1e-310")]


def call(fn, *a, **kw):
    """The call returns or raises jounce.Error; anything else (and a crash) fails the test."""
    try:
        fn(*a, **kw)
    except jounce.Error:
        pass


def test_fuzz_argument_conversion():
    rng = random.Random(17)
    qc = jounce.Model.preset("quarter-car-pwl")
    base = {"ic": {"x1": 0.01}, "t_end": 0.05, "dt_out": 0.01}
    keys = ["ic", "t_end", "dt_out", "outputs", "integrator", "rtol", "atol", "t0", "max_steps",
            "zeno_events", "zeno_window", "h_fixed", "callback", "road", "speed"]
    for key, junk in itertools.product(keys, JUNK):
        call(jounce.simulate, qc, **{**base, key: junk})
    for _ in range(300):  # several bad arguments at once
        kw = dict(base)
        for key in rng.sample(keys, 3):
            kw[key] = rng.choice(JUNK)
        call(jounce.simulate, qc, **kw)
    for junk in JUNK:
        call(jounce.simulate, junk, t_end=0.01)
        call(jounce.Model.preset, junk)
        call(jounce.Model.from_file, junk)
        call(jounce.Model.from_ini, junk)
        call(jounce.Model.from_ini, "[model]\ntype = quarter-car\n", source=junk)
        call(qc.copy().set, junk, 1)
        call(qc.copy().set, "damper.c1_rebound", junk)
        call(qc.copy().set, "spring.k1", junk)
        call(jounce.Model.preset, "quarter-car-pwl", linearized=junk)
        call(jounce.modes, qc, damped=junk)
        call(jounce.modes, qc, damped=True, branch=junk)
        for key in ("nnm", "branch", "master", "order", "pair", "master2"):
            call(jounce.nnm, qc, **{key: junk})
        for key in ("nnm", "amp", "order", "master", "tol", "branch", "t_end", "dt_out"):
            call(jounce.settle, qc, **{"amp": 0.02, "t_end": 0.2, key: junk})
        for key in ("grid", "job", "threads", "t_end", "ic"):
            call(jounce.sweep, qc, **{"grid": {"ic.x1": [0.01]}, "t_end": 0.05, key: junk})
        call(jounce.sweep, qc, {"ic.x1": [junk]}, t_end=0.05)
        # the jobs' own arguments, each with a job that takes it (the runs are short)
        for job, key in (("nnm", "amp"), ("nnm", "nnm"), ("nnm", "order"), ("nnm", "branch"),
                         ("settle", "tol"), ("ride", "road"), ("ride", "speed")):
            kw = {"t_end": 0.05} if job != "nnm" else {}
            if job == "ride":
                kw.update(road="step:height=1cm,at=0.1", speed=3)
            call(jounce.sweep, qc, **{"grid": {"amp": [0.01]}, "job": job, **kw, key: junk})
        call(jounce.sweep, qc, {"speed": [junk]}, job="ride", road="step:height=1cm,at=0.1",
             t_end=0.05)
        call(jounce.settle, qc, amp=0.02, t_end=0.2, road=junk, speed=3)
        call(jounce.settle, qc, amp=0.02, t_end=0.2, road="step:height=1cm,at=0.1", speed=junk)
        for key in ("road", "speed", "t_end", "ic", "dt_out", "at", "integrator", "rtol"):
            call(jounce.ride, qc, **{"road": "step:height=1cm,at=0.1", "speed": 3,
                                     "t_end": 0.05, key: junk})
        for key in ("road", "force", "freq", "amp", "speed", "period", "coord", "measure",
                    "method", "points", "ds_max", "integrator", "rtol", "atol"):
            call(jounce.frc, qc, **{"road": "sine:amplitude=1mm", "freq": 1.5, "amp": (1e-3, 2e-3),
                                    "points": 3, key: junk})
        for key in ("nnm", "order"):
            call(jounce.frc, qc, **{"road": "sine:amplitude=1mm", "freq": 1.5, "amp": (1e-3, 2e-3),
                                    "points": 3, "method": "rom", key: junk})
        call(jounce.simulate, qc, t_end=0.05, force=junk)
        call(jounce.simulate, qc, t_end=0.05, force=["mass=x1,amplitude=1,frequency=1", junk])
        try:
            grid = {junk: [0.01]}
        except TypeError:  # unhashable: no dict can hold it as a key
            grid = None
        call(jounce.sweep, qc, grid, t_end=0.05)
        n = jounce.nnm(qc, order=3)
        call(n.evaluate, junk, 0.0)
        call(n.evaluate, 0.01, junk)
        call(n.deviation, junk)
        call(n.residual, junk, junk)
        call(qc.energy, junk)


@pytest.mark.filterwarnings("ignore::DeprecationWarning")  # numpy: truth of an empty array
def test_fuzz_the_c_ride_and_frc():
    """The C ride(), frc(), figures() and settle() on a road check what the Python layer would
    have refused."""
    qc = jounce.Model.preset("quarter-car-pwl")._c
    rng = random.Random(9)
    ride = dict(model=qc, y0=[0.0] * 4, t0=0.0, t_end=0.02, dt_out=0.01, integrator="dop853",
                rtol=1e-8, atol=1e-10, max_steps=1000, zeno_events=50, zeno_window=0.0,
                h_fixed=1e-4, at_x=0.0, at_y=0.0, road=("step:height=1cm,at=0.01",), speed=1.0)
    frc = dict(model=qc, force=None, amplitude=1e-3, speed=0.0, by_freq=False, x0=1e-3,
               x1=2e-3, fixed=1.5, linear=False, period=1, coord=0, rms=False, points=3,
               ds_max=0.0, rtol=1e-8, atol=1e-10, integrator=None)
    fig = dict(model=qc, job="nnm", nnm=1, amp=0.01, branch=0, order=5, integrator="auto",
               rtol=1e-8, atol=1e-10)
    settle = dict(model=qc, nnm=1, order=5, master=-1, amp=0.02, tol=1e-3, branch=-1, refine=1,
                  t0=0.0, t_end=0.1, dt_out=0.01, rtol=1e-8, atol=1e-10, integrator="auto",
                  max_steps=1000, zeno_events=50, zeno_window=0.0,
                  road=("step:height=1cm,at=0.1",), speed=3.0)
    rom = dict(frc, rom=True, nnm=1, order=5)
    # the ROM's keys only: junk elsewhere in frc (by_freq from 1e-3 Hz) makes slow runs
    for fn, good, keys in ((_jounce.ride, ride, sorted(ride)), (_jounce.frc, frc, sorted(frc)),
                           (_jounce.figures, fig, sorted(fig)),
                           (_jounce.settle, settle, sorted(settle)),
                           (_jounce.frc, rom, ["rom", "nnm", "order"])):
        fn(**good)
        for _ in range(150):
            kw = dict(good)
            for k in rng.sample(keys, rng.randint(1, 2)):
                kw[k] = rng.choice(JUNK)
            try:
                fn(**kw)
            except (jounce.Error, TypeError, ValueError, OverflowError, MemoryError):
                pass


@pytest.mark.filterwarnings("ignore::DeprecationWarning")  # numpy: truth of an empty array
def test_fuzz_the_c_entry_points():
    """The private C functions check their arguments too: junk raises, never crashes."""
    qc = jounce.Model.preset("quarter-car-pwl")._c
    rng = random.Random(5)
    good = (qc, 0.0, 0.02, 0.01, "cvode-bdf-klu", 1e-8, 1e-10, 1000, 50, 0.0, 1e-4,
            ("step:height=1cm,at=0.1",), 3.0)
    runner = _jounce.runner(*good)
    for _ in range(400):
        args = list(good)
        for i in rng.sample(range(len(args)), rng.randint(1, 3)):
            args[i] = rng.choice(JUNK)
        try:
            _jounce.runner(*args)
        except (jounce.Error, TypeError, ValueError, OverflowError):
            pass
        sargs = [runner, [0.01, 0, 0, 0], None, True]
        for i in rng.sample(range(4), rng.randint(1, 2)):
            sargs[i] = rng.choice(JUNK)
        try:
            _jounce.simulate(*sargs)
        except (jounce.Error, TypeError, ValueError, OverflowError):
            pass
    for junk in JUNK:
        for fn, a in ((_jounce.load, (junk, None, "s", (), False)),
                      (_jounce.load, (None, junk, "s", (), False)),
                      (_jounce.load, ("quarter-car-pwl", None, "s", (junk,), False)),
                      (_jounce.modes, (junk, False, 0)), (_jounce.nnm, (qc, junk, 1, -1, 3)),
                      (_jounce.nnm, (qc, 0, junk, -1, 3)), (_jounce.nnm, (qc, 0, 1, junk, 3)),
                      (_jounce.nnm, (qc, 0, 1, -1, junk)), (_jounce.parse_quantity, (junk,)),
                      (_jounce.parse_speed, (junk,)), (_jounce.parse_length, (junk,))):
            try:
                fn(*a)
            except (jounce.Error, TypeError, ValueError, OverflowError):
                pass


def test_checked_arguments_kept_by_value_and_type():
    """simulate() keeps the checked options of a call for the next one with the same
    arguments: a value equal to a good one but of another type (True for 1) is still checked,
    and -0.0 is not taken for 0.0."""
    qc = jounce.Model.preset("quarter-car-pwl")
    jounce.simulate(qc, t_end=1, dt_out=0.5)
    with pytest.raises(jounce.InputError, match="t_end=True: not a finite number"):
        jounce.simulate(qc, t_end=True, dt_out=0.5)
    jounce.simulate(qc, t_end=1, dt_out=0.5, max_steps=1000)
    with pytest.raises(jounce.InputError, match="max_steps=1000.0: not an integer"):
        jounce.simulate(qc, t_end=1, dt_out=0.5, max_steps=1000.0)
    neg = jounce.simulate(qc, t_end=1, dt_out=0.5, t0=-0.0)
    pos = jounce.simulate(qc, t_end=1, dt_out=0.5, t0=0.0)
    neg2 = jounce.simulate(qc, t_end=1, dt_out=0.5, t0=-0.0)
    assert math.copysign(1, pos.t[0]) == 1
    assert math.copysign(1, neg.t[0]) == math.copysign(1, neg2.t[0])
    for i in range(200):  # more argument sets than are kept: each still runs as checked
        r = jounce.simulate(qc, t_end=0.01 + i * 1e-4, dt_out=0)
        assert r.t[-1] == 0.01 + i * 1e-4

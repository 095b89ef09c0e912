"""Every number the binding returns equals the command line's for the same run.

The CLI writes CSV with %.15g, and JSON through cJSON, which prints %.15g unless that is more
than one ulp off, then %.17g. The binding's values are formatted the same way and compared
as text (CSV) or as the doubles the JSON text reads back to, so any difference in options,
defaults, initial state parsing, model loading or event bookkeeping shows."""
import csv
import json
import math
import sys

import pytest

import jounce


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def g15(x):
    return "%.15g" % x


def js(x):
    """x as the CLI's JSON carries it (cJSON's print_number), read back."""
    if x is None or isinstance(x, (bool, int, str)):
        return x
    s = "%1.15g" % x
    t = float(s)
    if not abs(t - x) <= max(abs(t), abs(x)) * sys.float_info.epsilon:
        s = "%1.17g" % x
    return float(s)


def jsd(d):
    return {k: js(v) for k, v in d.items()}


CASES = [
    ("full-car-pwl", {"z": 0.1}, ["--ic", "z=0.1"], {}, [], {}),
    ("quarter-car-pwc", {"x1": "50mm"}, ["--ic", "x1=50mm"],
     {"damper.c1_rebound": 3500}, ["--set", "damper.c1_rebound=3500"], {}),
    ("full-car-pwc", {"beta": "6deg", "z": 0.02}, ["--ic", "beta=6deg", "--ic", "z=0.02"], {},
     [], {}),
    # on a road: a bump on the left track and a step on the right, at 36 km/h (the stop times
    # of their kinks and jumps, the rear wheels' delay), and a seeded ISO 8608 random road
    ("full-car-pwl", {}, [], {}, ["--road", "half-sine:height=70mm,length=0.5,at=1,track=left",
                                  "--road", "step:height=2cm,at=3,track=right",
                                  "--speed", "36kmh"],
     {"road": ["half-sine:height=70mm,length=0.5,at=1,track=left",
               "step:height=2cm,at=3,track=right"], "speed": "36kmh"}),
    ("full-car-pwl", {"z": 0.01}, ["--ic", "z=0.01"], {},
     ["--road", "iso8608:class=D,length=100,seed=7,coherence=0.5", "--speed", 20],
     {"road": "iso8608:class=D,length=100,seed=7,coherence=0.5", "speed": 20}),
    ("quarter-car-pwl", {}, [], {}, ["--road", "pothole:depth=4cm,length=0.4,at=2",
                                     "--speed", 15],
     {"road": ("pothole:depth=4cm,length=0.4,at=2",), "speed": 15.0}),
    # harmonic forces (--force), one with a phase, on a road too
    ("full-car-pwl", {}, [], {}, ["--force", "mass=z,amplitude=800,frequency=1.3,phase=0.2",
                                  "--force", "mass=alpha,amplitude=300,frequency=2",
                                  "--road", "sine:amplitude=3mm,frequency=4"],
     {"force": ["mass=z,amplitude=800,frequency=1.3,phase=0.2",
                "mass=alpha,amplitude=300,frequency=2"],
      "road": "sine:amplitude=3mm,frequency=4"}),
]


@pytest.mark.parametrize("preset,ic,ic_args,sets,set_args,kw", CASES)
def test_simulate_csv_and_json(tmp_path, cli, preset, ic, ic_args, sets, set_args, kw):
    traj, ev = tmp_path / "t.csv", tmp_path / "e.csv"
    p = cli("simulate", "--model", preset, *ic_args, *set_args, "--t-end", 2, "--dt-out", 0.002,
            "--out", traj, "--events", ev, "--json")
    cj = json.loads(p.stdout)
    m = jounce.Model.preset(preset)
    for k, v in sets.items():
        m.set(k, v)
    r = jounce.simulate(m, ic=ic, t_end=2, dt_out=0.002, **kw)
    check_run(r, m, traj, ev, cj)


def test_model_file_road(tmp_path, cli):
    """A model file's [road] drives the run without road= (as without --road), and road= and
    speed= replace its profiles and its speed."""
    ini = tmp_path / "car.ini"
    ini.write_text(cli("show", "--model", "full-car-pwl").stdout +
                   "\n[road]\nspeed = 54kmh\nprofile = ramp:height=3cm,length=2,at=4\n"
                   "profile2 = sine:amplitude=5mm,frequency=3\n")
    m = jounce.Model.from_file(ini)
    for args, kw in (([], {}), (["--speed", 8], {"speed": 8}),
                     (["--road", "half-sine:height=5cm,length=1,at=2"],
                      {"road": "half-sine:height=5cm,length=1,at=2"})):
        traj, ev = tmp_path / "t.csv", tmp_path / "e.csv"
        p = cli("simulate", "--model", ini, *args, "--t-end", 1.5, "--dt-out", 0.005, "--out",
                traj, "--events", ev, "--json")
        r = jounce.simulate(m, t_end=1.5, dt_out=0.005, **kw)
        check_run(r, m, traj, ev, json.loads(p.stdout))


def check_run(r, m, traj, ev, cj):
    """Result r has every row of the CLI's trajectory and events CSV and its JSON summary."""
    rows = read_csv(traj)
    assert rows[0] == ["t"] + m.states + ["mode"]
    assert len(rows) - 1 == len(r.t)
    for i, row in enumerate(rows[1:]):
        mine = [g15(r.t[i])] + [g15(v) for v in r.y[i]] + [str(r.branch[i])]
        assert row == mine, f"row {i}"

    erows = read_csv(ev)
    assert erows[0] == ["t", "guard", "direction", "from", "to"]
    assert len(erows) - 1 == len(r.events)
    for row, e in zip(erows[1:], r.events):
        assert row == [g15(e.t), e.guard, "rising" if e.direction > 0 else "falling",
                       str(e.from_branch), str(e.to_branch)]

    assert cj["final_state"] == jsd(r.final_state)
    for k in ("steps", "rhs_evals", "jac_evals", "events", "initial_branch", "final_branch",
              "t_final"):
        assert cj[k] == js(r.stats[k]), k
    assert len(r.events) >= 1 and r.stats["events"] >= 1  # the cases do switch


def test_warnings_as_the_cli(cli):
    """The run's diagnostics: the CLI's JSON "warnings" are the result's, issued as
    jounce.RunWarning."""
    p = cli("simulate", "--model", "quarter-car-pwl", "--ic", "x1=0.05", "--t-end", 1, "--rtol",
            0.01, "--json")
    want = json.loads(p.stdout)["warnings"]
    with pytest.warns(jounce.RunWarning) as rec:
        r = jounce.simulate(jounce.Model.preset("quarter-car-pwl"), ic={"x1": 0.05}, t_end=1,
                            rtol=0.01)
    assert want and r.warnings == want and [str(w.message) for w in rec] == want
    quiet = jounce.simulate(jounce.Model.preset("quarter-car-pwl"), ic={"x1": 0.05}, t_end=1)
    assert quiet.warnings == []


def test_simulate_other_integrators_and_tolerances(cli):
    for integ in ("arkode-erk", "cvode-adams", "arkode-dirk"):
        p = cli("simulate", "--model", "quarter-car-pwl", "--ic", "x1=0.05", "--t-end", 1,
                "--integrator", integ, "--rtol", "1e-8", "--atol", "1e-10", "--t0", "0.5",
                "--json")
        cj = json.loads(p.stdout)
        r = jounce.simulate(jounce.Model.preset("quarter-car-pwl"), ic={"x1": 0.05}, t0=0.5,
                            t_end=1, integrator=integ, rtol=1e-8, atol=1e-10)
        assert cj["final_state"] == jsd(r.final_state), integ
        assert cj["steps"] == r.stats["steps"], integ


def test_linearized_and_model_file(tmp_path, cli):
    ini = tmp_path / "car.ini"
    ini.write_text(cli("show", "--model", "full-car-pwl").stdout)
    p = cli("simulate", "--model", ini, "--linearized", "--ic", "alpha=2deg", "--t-end", 1,
            "--json")
    r = jounce.simulate(jounce.Model.from_file(ini, linearized=True), ic={"alpha": "2deg"},
                        t_end=1)
    assert json.loads(p.stdout)["final_state"] == jsd(r.final_state)
    # the same text through from_ini
    r2 = jounce.simulate(jounce.Model.from_ini(ini.read_text()).linearized(),
                         ic={"alpha": "2deg"}, t_end=1)
    assert r2.final_state == r.final_state


def test_modes_json(cli):
    for args, kw in ((["--model", "full-car-pwl"], {}),
                     (["--model", "full-car-pwl", "--damped", "--branch", 5],
                      {"damped": True, "branch": 5})):
        cj = json.loads(cli("modes", *args, "--json").stdout)
        md = jounce.modes(jounce.Model.preset("full-car-pwl"), **kw)
        assert len(cj["modes"]) == len(md)
        for j, cm in enumerate(cj["modes"]):
            assert cm["frequency_hz"] == js(md.frequency_hz[j])
            assert cm["omega"] == js(md.omega[j])
            assert cm["damping_ratio"] == js(md.damping_ratio[j])
            assert cm["dominant"] == md.dominant[j]
            shape = md.shape(j + 1)
            for name, v in cm["shape"].items():
                assert v == js(shape[name].real)
            if kw:
                assert cm["lambda_re"] == js(md.eigenvalue[j].real)
                assert cm["lambda_im"] == js(md.eigenvalue[j].imag)
                for name, v in cm["shape_im"].items():
                    assert v == js(shape[name].imag)


def test_nnm_json(cli):
    cj = json.loads(cli("nnm", "--model", "full-car-pwc", "--nnm", 2, "--branch", 3, "--order",
                        5, "--json", "-").stdout)
    n = jounce.nnm(jounce.Model.preset("full-car-pwc"), nnm=2, branch=3, order=5)
    assert (cj["master"], cj["order"], cj["branch"], cj["nnm"]) == (n.master, n.order, n.branch,
                                                                     n.number)
    assert cj["frequency_hz"] == js(n.frequency_hz)
    assert cj["omega"] == js(n.omega) and cj["damping_ratio"] == js(n.damping_ratio)
    terms = {tuple(e): i for i, e in enumerate(n.exps.tolist())}
    assert len(cj["slaves"]) == len(n.slaves)
    for s in cj["slaves"]:
        X, Y = n.slaves[s["name"]]
        for which, vec in (("X", X), ("Y", Y)):
            listed = {(p, q): c for p, q, c in s[which]}
            for (p, q), i in terms.items():
                assert js(vec[i]) == listed.get((p, q), 0.0), (s["name"], which, p, q)
    for cd, d in zip(cj["degrees"], n.degrees):
        assert cd["rcond"] == js(d["rcond"]) and cd["resonance"] == js(d["resonance"])


def test_settle_json(cli):
    cj = json.loads(cli("settle", "--model", "quarter-car-pwl", "--nnm", 1, "--amp", 0.05,
                        "--json").stdout)
    s = jounce.settle(jounce.Model.preset("quarter-car-pwl"), nnm=1, amp=0.05)
    assert cj["consistent_branches"] == s.consistent_branches
    assert cj["initial_branch"] == s.initial_branch and cj["t_end"] == js(s.t_end)
    assert cj["master"] == s.master and cj["steps"] == s.steps
    assert cj["nnms_computed"] == s.nnms_computed
    assert len(cj["switches"]) == len(s.switches) > 0
    for cs, ms in zip(cj["switches"], s.switches):
        for k, v in cs.items():
            assert js(ms[k]) == v, k
    names = {"delta": "delta_after", "branch": "to"}  # the start segment's keys in the JSON
    for k, v in cj["start"].items():
        assert js(s.start[names.get(k, k)]) == v, k
    for k, v in cj["summary"].items():
        assert js(s.summary[k]) == v, k
    assert cj["series_check"]["reliable"] == s.series_check["reliable"]
    assert cj["series_check"]["branches"] == [jsd(b) for b in s.series_check["branches"]]


def test_sweep_csv(tmp_path, cli):
    out = tmp_path / "w.csv"
    cli("sweep", "--job", "simulate", "--model", "quarter-car-pwl", "--sweep",
        "ic.x1=0.01,0.03,0.05", "--sweep", "set.damper.c1_rebound=2000,4000", "--t-end", 1,
        "--threads", 1, "--quiet", "--out", out)
    rows = read_csv(out)
    mine = jounce.sweep(jounce.Model.preset("quarter-car-pwl"),
                        {"ic.x1": [0.01, 0.03, 0.05], "set.damper.c1_rebound": [2000, 4000]},
                        t_end=1, threads=2)
    header = rows[0]
    assert header == list(mine[0].keys())
    for row, m in zip(rows[1:], mine):
        conv = [str(m[h]) if isinstance(m[h], (int, str)) else "%.12g" % m[h] for h in header]
        assert row == conv


def test_sweep_settle_csv(tmp_path, cli):
    out = tmp_path / "s.csv"
    cli("sweep", "--job", "settle", "--model", "quarter-car-pwl", "--sweep", "amp=0.02,0.05",
        "--t-end", 1.5, "--threads", 1, "--quiet", "--out", out)
    rows = read_csv(out)
    mine = jounce.sweep(jounce.Model.preset("quarter-car-pwl"), {"amp": [0.02, 0.05]},
                        job="settle", t_end=1.5)
    assert rows[0] == list(mine[0].keys())
    for row, m in zip(rows[1:], mine):
        conv = []
        for h in rows[0]:
            v = m[h]
            if v is None:
                conv.append("")
            elif isinstance(v, (int, str)):
                conv.append(str(v))
            else:
                conv.append(("%.6g" if h == "max_relative_residual" else "%.12g") % v)
        assert row == conv
    assert not math.isnan(mine[0]["n_switches"])


def test_heave_figure_script_matches_jounce_compare(tmp_path, cli, capsys):
    """docs/python.md's figure script runs, and the differences it prints are those of
    `jounce compare` on the same case."""
    import os
    import re

    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "examples"))
    import heave_figure

    heave_figure.main(str(tmp_path / "heave.png"))
    mine = capsys.readouterr().out
    assert (tmp_path / "heave.png").stat().st_size > 10000
    line = cli("compare", "--model", "full-car", "--ic", "z=100mm", "--t-end", 5).stdout
    for name in ("z", "alpha", "x1"):
        want = re.search(rf"\b{name} ([0-9.e+-]+) (mm|deg) \(t=([0-9.e+-]+)\)", line)
        got = re.search(rf"^{name}: largest difference ([0-9.e+-]+) (mm|deg) at t = ([0-9.e+-]+) s",
                        mine, re.M)
        assert want and got and want.groups() == got.groups(), name


def test_road_step_settles_on_the_step():
    """Independent of the CLI: after a step of height H the quarter car comes to rest H higher
    (positions from the static equilibrium; the springs carry the same load as before)."""
    m = jounce.Model.preset("quarter-car-pwl")
    r = jounce.simulate(m, t_end=30, dt_out=0.01, road="step:height=2cm,at=1", speed=10)
    f = r.final_state
    for name in m.coords:
        assert abs(f[name] - 0.02) < 1e-7, name
        assert abs(f[name + "_dot"]) < 1e-6, name
    before = r.t < 0.1 - 1e-12  # at rest on the flat before the wheel meets the step at 0.1 s
    assert abs(r.y[before]).max() == 0.0 and len(r.events) > 0


def test_wide_branch_sweeps_match(tmp_path, cli):
    """`jounce sweep --branch` and `jounce settle --branch` take a branch of any width, as the
    binding does: the nnm job's rows of a branch beyond 2^30 are the binding's (which
    test_api.py checks against numpy's eigenvalues, as here), settle's start branch is the
    one given, and the jobs without a branch refuse one, as jounce.sweep does."""
    from test_api import wide_eigenvalues, wide_model

    model = wide_model()
    ini = tmp_path / "wide.ini"
    ini.write_text(model.ini())
    out = tmp_path / "n.csv"
    branch = 2**33 - 1
    cli("sweep", "--job", "nnm", "--model", ini, "--sweep", "set.element.d32.c1_rebound=0.1,0.9",
        "--branch", hex(branch), "--order", 3, "--quiet", "--out", out)
    rows = read_csv(out)
    mine = jounce.sweep(model, {"set.element.d32.c1_rebound": [0.1, 0.9]}, job="nnm",
                        branch=branch, order=3)
    assert rows[0] == list(mine[0].keys()) and len(rows) == 3
    for row, m in zip(rows[1:], mine):
        lam = wide_eigenvalues(branch, {32: m["set.element.d32.c1_rebound"]})[0]
        assert abs(float(row[3]) - abs(lam) / (2 * math.pi)) < 1e-11 * abs(lam)
        conv = [str(m[h]) if isinstance(m[h], (int, str)) else
                ("%.6g" if h in ("residual", "drift", "max_delta") else "%.12g") % m[h]
                for h in rows[0]]
        assert row == conv
    assert rows[1][3] != rows[2][3]  # bit 32 puts damper 32's swept c1_rebound in
    # settle: the start branch as given, beyond 2^30, and the binding's run from it
    b0 = jounce.settle(model, nnm=1, amp=0.05).initial_branch
    assert b0 >= 2**30
    s = jounce.settle(model, nnm=1, amp=0.05, branch=b0)
    cj = json.loads(cli("settle", "--model", ini, "--nnm", 1, "--amp", 0.05, "--branch", hex(b0),
                        "--json").stdout)
    assert cj["initial_branch"] == hex(b0) and cj["initial_branch_choice"] == "--branch"
    assert cj["t_end"] == js(s.t_end) and len(cj["switches"]) == len(s.switches)
    cli("sweep", "--job", "settle", "--model", ini, "--sweep", "amp=0.05", "--t-end", s.t_end,
        "--branch", b0, "--quiet", "--out", out)  # decimal beyond 2^30 too
    rows = read_csv(out)
    assert rows[1][rows[0].index("initial_branch")] == hex(b0)
    cli("settle", "--model", ini, "--nnm", 1, "--amp", 0.05, "--branch", hex(b0), "--sweep",
        "amp=0.05", "--quiet", "--out", out)  # the map: the same sweep, its end time from b0
    assert read_csv(out)[1] == rows[1]
    p = cli("sweep", "--job", "nnm", "--model", ini, "--sweep", "amp=0.01", "--branch",
            hex(2**33), "--out", out, check=False)
    assert p.returncode == 2 and "--branch 0x200000000: not a branch of this model" in p.stderr
    for job, why in (("skeleton", "conservative twin, which has no dampers"),
                     ("transmissibility", "linearised twin"),
                     ("simulate", "the branch its initial state enters"), ("ride", "initial")):
        span = ["--t-end", 0.1] if job in ("simulate", "ride") else []
        p = cli("sweep", "--job", job, "--model", "quarter-car-pwl", "--sweep", "amp=0.01",
                *span, "--branch", 0, "--out", out, check=False)
        assert p.returncode == 2 and f"--job {job} takes no branch (" in p.stderr, p.stderr
        assert why in p.stderr

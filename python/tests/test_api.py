"""The shape of the Python API: results by name, outputs, pandas frames, initial states in
every accepted form, model overrides, NNM evaluation over arrays, held-branch modes, failed
sweep cases."""

import numpy as np
import pandas
import pytest

import jounce


def test_result_columns_outputs_and_pandas():
    car = jounce.Model.preset("full-car-pwl")
    r = jounce.simulate(car, ic={"z": 0.1}, t_end=1)
    assert r.columns == car.states and r.y.shape == (len(r.t), 14)
    assert np.array_equal(r["z"], r.y[:, 0]) and np.array_equal(r["x4_dot"], r.y[:, 13])
    df = r.to_pandas()
    assert list(df.columns) == ["t"] + car.states + ["mode"]
    assert np.array_equal(df["t"].to_numpy(), r.t) and np.array_equal(df["mode"], r.branch)
    ev = r.events.to_pandas()
    assert list(ev.columns) == ["t", "guard", "direction", "from", "to"] and len(ev) == len(r.events)
    sub = jounce.simulate(car, ic={"z": 0.1}, t_end=1, outputs=["alpha", "z", "energy"])
    assert sub.columns == ["alpha", "z", "energy"]
    assert np.array_equal(sub["z"], r["z"]) and np.array_equal(sub["alpha"], r["alpha"])
    assert np.array_equal(sub["energy"], car.energy(r.y))
    # the grid: every dt_out plus a row per switch, kinds marked
    grid = r.t[r.kind == jounce.GRID]
    assert len(grid) == 1001 and np.allclose(np.diff(grid), 1e-3)
    assert (r.kind == jounce.EVENT).sum() == r.stats["events"]


def test_initial_states_in_every_form():
    qc = jounce.Model.preset("quarter-car-pwl")
    a = jounce.simulate(qc, ic={"x1": 0.05}, t_end=0.5)
    b = jounce.simulate(qc, ic={"x1": "50mm"}, t_end=0.5)
    c = jounce.simulate(qc, ic=[0.05, 0, 0, 0], t_end=0.5)
    d = jounce.simulate(qc, ic=np.array([0.05, 0, 0, 0]), t_end=0.5)
    for x in (b, c, d):
        assert np.array_equal(a.y, x.y)
    car = jounce.Model.preset("full-car")
    e = jounce.simulate(car, ic={"beta": "6deg"}, t_end=0.1)
    assert np.isclose(e.y[0, 2], 6 * np.pi / 180, rtol=1e-15, atol=0)
    rest = jounce.simulate(qc, t_end=0.5)
    assert not rest.y.any() and len(rest.events) == 0


def test_model_overrides_and_sources(tmp_path, monkeypatch):
    m = jounce.Model.preset("quarter-car-pwl")
    m.set("damper.c1_rebound", 3500).set("spring.k1", 60000.5)
    assert m.overrides == ["damper.c1_rebound=3500", "spring.k1=60000.5"]
    text = m.ini()
    assert "c1_rebound = 3500" in text and "k1 = 60000.5" in text
    again = jounce.Model.from_ini(text, source="mine")
    r1 = jounce.simulate(m, ic={"x1": 0.05}, t_end=1)
    r2 = jounce.simulate(again, ic={"x1": 0.05}, t_end=1)
    assert np.array_equal(r1.y, r2.y)
    # a file whose name is a preset name is read as the file
    monkeypatch.chdir(tmp_path)
    (tmp_path / "quarter-car-pwl").write_text(text)
    f = jounce.Model.from_file("quarter-car-pwl")
    assert np.array_equal(jounce.simulate(f, ic={"x1": 0.05}, t_end=1).y, r1.y)
    assert set(jounce.presets()) >= {"quarter-car-pwl", "full-car-pwl"}
    assert "cvode-bdf-klu" in jounce.integrators()
    lin = m.linearized()
    assert lin.is_linearized and lin.overrides == m.overrides and not m.is_linearized
    assert lin.guards == [] and m.guards == ["suspension"]


def test_nnm_evaluation_over_arrays():
    n = jounce.nnm(jounce.Model.preset("full-car-pwc"), order=5)
    assert n.master == "z" and n.coef.shape == (14, len(n.exps))
    u = np.linspace(-0.05, 0.05, 7)
    v = np.zeros((3, 1))
    y = n.evaluate(u, v)
    assert y.shape == (3, 7, 14)
    assert np.array_equal(y[1, 4], n.evaluate(u[4], 0.0))
    assert np.allclose(y[..., 0], np.broadcast_to(u, (3, 7)))  # the master is itself
    assert np.allclose(n.deviation(y), 0, atol=1e-12)  # points on the manifold
    x1_coef, x1dot_coef = n.slaves["x1"]
    # evaluation is the series: sum of coef * u^p v^q
    p, q = n.exps[:, 0], n.exps[:, 1]
    uu, vv = 0.03, -0.1
    assert np.isclose(np.sum(x1_coef * uu**p * vv**q), n.evaluate(uu, vv)[3], rtol=1e-13)


def test_held_branch_modes():
    """Held branches of a two-mass chain with dry friction on ga (bits 0-1) and ab (bits 2-3),
    against closed forms: ab stuck (branch 8), a and b one body on k_ga + k_gb; ga stuck
    (branch 2), b alone on k_ab + k_gb, damped by its own damper c."""
    ini = ("[model]\ntype = network\n[mass.a]\nmass = 1\n[mass.b]\nmass = 2\n"
           "[element.ga]\nbetween = a ground\nk1 = 100\nfriction = 2\n"
           "[element.ab]\nbetween = a b\nk1 = 50\nfriction = 1.5\n"
           "[element.gb]\nbetween = b ground\nk1 = 30\ndamper = linear\nc = 4\n")
    m = jounce.Model.from_ini(ini)
    md = jounce.modes(m, branch=8)
    assert len(md) == 1 and md.branch == 8 and not md.damped
    assert abs(md.omega[0] - np.sqrt(130 / 3)) < 1e-12 * np.sqrt(130 / 3)
    assert abs(md.shape(1)["a"] - md.shape(1)["b"]) < 1e-14
    md = jounce.modes(m, damped=True, branch=2)
    z, w2 = 4 / (2 * 2), 80 / 2
    assert len(md) == 1 and md.branch == 2 and abs(md.shape(1)["a"]) < 1e-14
    assert abs(md.eigenvalue[0] - complex(-z, np.sqrt(w2 - z * z))) < 1e-12
    with pytest.raises(jounce.InputError, match="branch=1 needs damped=True"):
        jounce.modes(m, branch=1)  # sliding: no constraint, so no branch of its own


def test_sweep_failed_cases_are_rows():
    rows = jounce.sweep(jounce.Model.preset("quarter-car-pwl"),
                        {"set.body.mass": [592.25, -1.0]}, t_end=0.5, threads=2, ic={"x1": 0.05})
    assert [r["status"] for r in rows] == ["ok", "failed"]
    assert rows[1]["events"] is None and "mass" in rows[1]["error"]
    assert rows[0]["error"] == "" and rows[0]["events"] >= 1
    arr = jounce.sweep(jounce.Model.preset("quarter-car-pwl"),
                       {"set.body.mass": [592.25, -1.0]}, t_end=0.5, as_array=True)
    assert arr["events"][1] == -1 and np.isnan(arr["final_state_norm"][1])
    assert isinstance(pandas.DataFrame(rows), pandas.DataFrame)


WIDE_PAIRS = [("a", "b"), ("b", "c"), ("a", "ground")]
WIDE_MASS = {"a": 2.0, "b": 1.0, "c": 1.5}
WIDE_SPRINGS = (("ga", "a", "ground", 1000), ("ab", "a", "b", 500), ("cg", "c", "ground", 600))


def wide_model(extra=()):
    """33 piecewise dampers (c1_compression, c1_rebound of damper i below) on three pairs of a
    three-mass network, WIDE_PAIRS[i % 3]; `extra`: more INI lines."""
    ini = ["[model]", "type = network"]
    for m, mass in WIDE_MASS.items():
        ini += [f"[mass.{m}]", f"mass = {mass}"]
    for name, p, q, k in WIDE_SPRINGS:
        ini += [f"[element.{name}]", f"between = {p} {q}", f"k1 = {k}"]
    for i in range(33):
        p, q = WIDE_PAIRS[i % 3]
        ini += [f"[element.d{i}]", f"between = {p} {q}", "damper = piecewise-linear",
                f"c1_compression = {0.05 + 0.001 * i}", f"c1_rebound = {0.15 + 0.002 * i}"]
    return jounce.Model.from_ini("\n".join(ini + list(extra)) + "\n")


def wide_eigenvalues(branch, rebound=None):
    """The eigenvalues (Im > 0, by |lambda|) of the state matrix of wide_model's branch
    `branch`, assembled here from the network's parameters (bit i: damper i in rebound);
    rebound {i: c1}: damper i's c1_rebound instead of wide_model's."""
    coords = list(WIDE_MASS)
    ix = {c: i for i, c in enumerate(coords)}

    def vec(p, q):
        b = np.zeros(3)
        b[ix[p]] = 1.0
        if q != "ground":
            b[ix[q]] = -1.0
        return b

    K = sum(k * np.outer(vec(p, q), vec(p, q)) for _, p, q, k in WIDE_SPRINGS)
    M = np.diag([WIDE_MASS[c] for c in coords])
    C = np.zeros((3, 3))
    for i in range(33):
        c = ((rebound or {}).get(i, 0.15 + 0.002 * i) if branch >> i & 1 else
             0.05 + 0.001 * i)
        b = vec(*WIDE_PAIRS[i % 3])
        C += c * np.outer(b, b)
    A = np.block([[np.zeros((3, 3)), np.eye(3)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    return sorted(lam[lam.imag > 0], key=abs)


def test_wide_branches_are_python_ints():
    # beyond an int's 30 bits the branches are Python ints of the bits (bit j = damper j in
    # rebound), checked here against what the events say and against the signs of the pairs'
    # velocities, not against jounce
    pairs = WIDE_PAIRS
    model = wide_model()
    seen = []
    r = jounce.simulate(model, ic={"a": 0.1}, t_end=1,
                        callback=lambda t, y, b, e: seen.append((b, e)) and None)
    ev = r.events
    assert r.branch.dtype == object and ev.from_branch.dtype == object and len(ev) > 30
    assert any(b >= 2 ** 30 for b in ev.to_branch)
    prev = r.stats["initial_branch"]
    for t in np.unique(ev.t):
        at = ev.t == t
        (fr,), (to,) = set(ev.from_branch[at]), set(ev.to_branch[at])
        flips = sum(1 << int(j) for j in ev.guard_index[at])
        assert fr == prev and to == fr ^ flips
        assert all(((to >> int(j)) & 1) == (d > 0) for j, d in zip(ev.guard_index[at], ev.direction[at]))
        # the row at the switch is in the new branch, as is the callback's branch there
        assert to in r.branch[(r.t == t) & (r.kind == jounce.EVENT)]
        prev = to
    assert r.stats["final_branch"] == prev == r.branch[-1]
    v = dict(zip(model.states, r.y[-1]))
    vel = {"ground": 0.0, **{m: v[m + "_dot"] for m in "abc"}}
    signs = [vel[p] - vel[q] >= 0 for p, q in pairs]
    assert prev == sum(1 << i for i in range(33) if signs[i % 3])
    switches = [(b, e) for b, e in seen if e]
    assert len(switches) == len(np.unique(ev.t))
    assert all(b == e[0][3] and all(x[3] == b for x in e) for b, e in switches)


def test_wide_branch_modes_and_nnm():
    # modes and nnm take a branch of any width: the damped modes of a branch beyond 2^30 against
    # numpy's eigenvalues of the state matrix assembled here from the network's parameters
    model = wide_model()
    for branch in (2**33 - 1, (2**33 - 1) ^ 0b101, 2**31):
        assert branch >= 2**30
        want = wide_eigenvalues(branch)
        md = jounce.modes(model, damped=True, branch=branch)
        assert md.branch == branch and len(md) == 3
        got = sorted(md.eigenvalue, key=abs)
        assert max(abs(g - w) / abs(w) for g, w in zip(got, want)) < 1e-10
        nn = jounce.nnm(model, nnm=1, branch=branch, order=3)
        assert nn.branch == branch
        assert abs(nn.eigenvalue - want[0]) < 1e-10 * abs(want[0])
    with pytest.raises(jounce.InputError, match="not a branch of this model"):
        jounce.modes(model, damped=True, branch=2**33)
    with pytest.raises(jounce.InputError, match="needs damped=True"):
        jounce.modes(model, branch=2**31)
    with pytest.raises(jounce.InputError, match="out of range, allowed 0 or more"):
        jounce.nnm(model, branch=-1)


def test_wide_branch_sweep_jobs():
    # sweep's nnm job takes a branch of any width. Each case against numpy's eigenvalues of its
    # own state matrix (damper 32's c1_rebound is swept, and bit 32 puts it in rebound), against
    # jounce.nnm of the same case and branch, and its check against the closed form: every
    # branch of the network is linear, so the manifold is the eigenplane and the flow from it
    # stays on it (residual, drift and deviation at round-off)
    model = wide_model()
    grid = {"set.element.d32.c1_rebound": [0.1, 0.9], "amp": [0.01, 0.03]}
    for branch in (2**33 - 1, 2**32 + 0b101, 2**31 + 1):
        rows = jounce.sweep(model, grid, job="nnm", branch=branch, order=3, threads=2)
        assert [r["status"] for r in rows] == ["ok"] * 4
        for r in rows:
            c1 = r["set.element.d32.c1_rebound"]
            lam = wide_eigenvalues(branch, {32: c1})[0]
            assert abs(r["frequency_hz"] - abs(lam) / (2 * np.pi)) < 1e-10 * abs(lam)
            assert abs(r["zeta"] + lam.real / abs(lam)) < 1e-10
            one = jounce.nnm(model.copy().set("element.d32.c1_rebound", c1), nnm=1,
                             branch=branch, order=3)
            assert one.branch == branch and r["master"] == one.master
            assert r["frequency_hz"] == pytest.approx(one.frequency_hz, rel=1e-14)
            assert r["zeta"] == pytest.approx(one.damping_ratio, rel=1e-12)
            assert r["residual"] < 1e-12 and r["drift"] < 1e-12 and r["max_delta"] < 1e-10
        # damper 32 acts with its c1_rebound only where bit 32 is set
        assert (rows[0]["zeta"] != rows[2]["zeta"]) == bool(branch >> 32 & 1)
    for bad, match in ((2**64 - 1, "not a branch of this model"), (2**33, "not a branch of this"),
                       (-1, "out of range, allowed 0 or more"), (-2**70, "allowed 0 or more"),
                       (1.5, "not an integer"), ("0x1", "not an integer")):
        with pytest.raises(ValueError if isinstance(bad, int) else TypeError, match=match):
            jounce.sweep(model, {"amp": [0.01]}, job="nnm", branch=bad)
    # where a branch cannot have an NNM, the reason: bit 33 engages a soft stop (a constant
    # force), and a rigid stop is an impact whatever the branch
    soft = wide_model(["[element.stop]", "between = a ground", "k1 = 0", "gap_rebound = 0.02",
                       "stop_k1 = 1e5"])
    assert jounce.sweep(soft, {"amp": [0.01]}, job="nnm", branch=2**33 - 1)[0]["status"] == "ok"
    with pytest.raises(jounce.InputError, match="0x3ffffffff has element stop in a stop"):
        jounce.sweep(soft, {"amp": [0.01]}, job="nnm", branch=2**34 - 1)
    rigid = wide_model(["[element.stop]", "between = a ground", "gap = 0.02",
                        "restitution = 0.5"])
    with pytest.raises(jounce.InputError, match="rigid stop .* an impact is a jump"):
        jounce.sweep(rigid, {"amp": [0.01]}, job="nnm", branch=2**33 - 1)
    # the other jobs have no branch: a branch is refused, with why
    q = jounce.Model.preset("quarter-car-pwl")
    for job, why in (("skeleton", "conservative twin, which has no dampers"),
                     ("transmissibility", "linearised twin"),
                     ("simulate", "the branch its initial state enters"), ("ride", "initial")):
        kw = {"t_end": 0.1} if job in ("simulate", "ride") else {}
        for b in (0, 2**33 - 1):
            with pytest.raises(jounce.InputError, match=f"job={job} takes no branch .*{why}"):
                jounce.sweep(q, {"amp": [0.01]}, job=job, branch=b, **kw)


def test_wide_settle():
    # settle on the 33-damper network gives its branches as Python ints (they were -1 beyond
    # 2^30): the start branch is the signs of the pairs' velocities at the manifold point
    # (u = amp, v = 0) of its own NNM (the self-consistency settle promises, computed here),
    # the switches chain from it, and the start branch given back in is the one taken
    model = wide_model()
    r = jounce.settle(model, nnm=1, amp=0.05)
    b0 = r.initial_branch
    assert b0 >= 2**30 and b0 in r.consistent_branches
    n = len(model.coords)
    y = jounce.nnm(model, nnm=1, branch=b0, master=r.master).evaluate(0.05, 0.0)
    vel = {"ground": 0.0, **{c: y[n + i] for i, c in enumerate(model.coords)}}
    signs = [vel[p] - vel[q] >= 0 for p, q in WIDE_PAIRS]
    assert b0 == sum(1 << i for i in range(33) if signs[i % 3])
    assert r.start["from"] == -1 and r.start["to"] == b0 and len(r.switches) > 3
    prev = b0
    for s in r.switches:
        assert s["from"] == prev and s["to"] != prev
        prev = s["to"]
    assert all(x["branch"] >= 0 for x in r.series_check["branches"])
    again = jounce.settle(model, nnm=1, amp=0.05, branch=b0)
    assert again.initial_branch == b0
    assert [s["to"] for s in again.switches] == [s["to"] for s in r.switches]
    with pytest.raises(jounce.InputError, match="not a branch of this model"):
        jounce.settle(model, nnm=1, amp=0.05, branch=2**64 - 1)  # beyond a long, beyond 33 bits
    # the sweep's settle job starts from the same branch (b0, checked above) and gives it back
    for branch in (None, b0):
        row, = jounce.sweep(model, {"amp": [0.05]}, job="settle", t_end=r.t_end, branch=branch)
        assert row["initial_branch"] == b0 and row["n_switches"] == len(r.switches)

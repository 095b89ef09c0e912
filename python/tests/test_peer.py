"""The binding's numbers against what does not come from jounce: SciPy's solve_ivp with events
on the quarter car written out by hand (parameters from the design notes' Table 2), energy
conservation of an undamped network, the quarter car's modes from its 2x2 matrices, and the
NNM's invariance equation checked by finite differences on a hand-written flow."""
import pathlib

import numpy as np
from scipy.integrate import solve_ivp

import jounce

M, m, KT, K = 592.25, 108.5, 258000.0, 55000.0  # quarter car, Table 2
C_COMP, C_REB = 1000.0, 3000.0  # quarter-car-pwl dampers (design notes)


def qc_flow(t, y, c):
    x1, x2, v1, v2 = y
    f = K * (x1 - x2) + c * (v1 - v2)  # suspension force, deflection U = x1 - x2
    return [v1, v2, -f / M, (f - KT * x2) / m]


def scipy_quarter_pwl(x10, t_end):
    """Events where V = x1' - x2' crosses zero; restart in the other branch."""
    y, t, rebound = np.array([x10, 0, 0, 0.0]), 0.0, None
    # from rest V = 0: the branch the motion enters, by the sign of V' = x1'' - x2''
    a = qc_flow(0, y, 0.0)
    rebound = a[2] - a[3] >= 0
    times, segs = [], []
    while t < t_end:
        def guard(t, y, c):
            return y[2] - y[3]

        guard.terminal = True
        guard.direction = -1 if rebound else 1
        sol = solve_ivp(qc_flow, (t, t_end), y, args=(C_REB if rebound else C_COMP,),
                        method="DOP853", rtol=1e-12, atol=1e-14, events=guard, dense_output=True)
        segs.append(sol)
        if sol.status == 1:
            t, y = sol.t_events[0][0], sol.y_events[0][0]
            times.append(t)
            rebound = not rebound
        else:
            t = t_end
    return np.array(times), segs


def test_quarter_car_events_and_states_against_solve_ivp():
    r = jounce.simulate(jounce.Model.preset("quarter-car-pwl"), ic={"x1": 0.05}, t_end=3,
                        dt_out=0.01)
    times, segs = scipy_quarter_pwl(0.05, 3.0)
    assert len(times) == len(r.events) > 5
    assert np.max(np.abs(times - r.events.t)) < 1e-8
    # the states on the grid
    for ti, yi in zip(r.t[r.kind == jounce.GRID][::25], r.y[r.kind == jounce.GRID][::25]):
        seg = next(s for s in segs if s.t[0] <= ti <= s.t[-1])
        assert np.max(np.abs(seg.sol(ti) - yi)) < 1e-8 * max(1.0, np.max(np.abs(yi)))
    # the direction alternates: compression first (the spring pulls the body down)
    assert r.events.direction[0] == 1 and all(
        r.events.direction[k] == -r.events.direction[k - 1] for k in range(1, len(r.events)))


# the two masses of tests/data/two_masses.ini (which the CLI tests share) and their elements
NETWORK = (pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" /
           "two_masses.ini").read_text() + """[element.ground_a]
between = a ground
k1 = 1000
k3 = 1e5
[element.a_b]
between = a b
k1 = 400
"""


def energy_of(y):
    """Hand-written energy of NETWORK: kinetic + spring potentials."""
    a, b, va, vb = y.T
    return (0.5 * 2 * va**2 + 0.5 * 1 * vb**2 + 0.5 * 1000 * a**2 + 1e5 * a**4 / 4
            + 0.5 * 400 * (a - b) ** 2)


def test_undamped_network_conserves_energy():
    model = jounce.Model.from_ini(NETWORK, source="network")
    r = jounce.simulate(model, ic={"a": 0.1, "b": -0.05}, t_end=10, outputs=model.states +
                        ["energy"])
    e = energy_of(r.y[:, :4])
    assert np.max(np.abs(e - e[0])) / e[0] < 1e-7
    assert np.allclose(r["energy"], e, rtol=1e-12)  # the library's energy is the same sum
    assert len(r.events) == 0


def test_dissipation_makes_energy_fall():
    r = jounce.simulate(jounce.Model.preset("full-car-pwl"), ic={"z": 0.1, "beta": 0.03},
                        t_end=3, outputs=["z", "energy"])
    e = r["energy"]
    assert np.all(np.diff(e) <= 1e-12 * e[0]) and e[-1] < 0.2 * e[0]


def test_quarter_car_modes_against_eigh():
    Mm = np.diag([M, m])
    Km = np.array([[K, -K], [-K, K + KT]])
    from scipy.linalg import eigh

    w2, phi = eigh(Km, Mm)
    md = jounce.modes(jounce.Model.preset("quarter-car-pwl"))
    assert np.allclose(md.omega, np.sqrt(w2), rtol=1e-12)
    for j in range(2):
        v = phi[:, j] / np.linalg.norm(phi[:, j])
        v = v * np.sign(v[np.argmax(np.abs(v))])
        assert np.allclose(md.shapes[j], v, atol=1e-12)
    # damped, branch 1 (rebound): the state matrix's eigenvalues
    C = np.array([[C_REB, -C_REB], [-C_REB, C_REB]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-np.linalg.solve(Mm, Km), -np.linalg.solve(Mm, C)]])
    lam = np.linalg.eigvals(A)
    lam = sorted(lam[lam.imag > 0], key=abs)
    dm = jounce.modes(jounce.Model.preset("quarter-car-pwl"), damped=True, branch=1)
    assert np.allclose(dm.eigenvalue, lam, rtol=1e-10)


def test_linear_branch_nnm_is_the_eigenplane():
    """In a branch of the piecewise-linear car the NNM is the plane of the damped eigenvector."""
    n = jounce.nnm(jounce.Model.preset("quarter-car-pwl"), nnm=1, branch=0, order=5)
    Mm = np.diag([M, m])
    Km = np.array([[K, -K], [-K, K + KT]])
    C = np.array([[C_COMP, -C_COMP], [-C_COMP, C_COMP]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-np.linalg.solve(Mm, Km), -np.linalg.solve(Mm, C)]])
    lam, vec = np.linalg.eig(A)
    k = min((i for i in range(4) if lam[i].imag > 0), key=lambda i: abs(lam[i]))
    w = vec[:, k]
    for u, v in ((0.03, 0.0), (-0.01, 0.2), (0.02, -0.1)):
        # the real state a Re w - b Im w with x1 = u, x1' = v
        ab = np.linalg.solve([[w[0].real, -w[0].imag], [w[2].real, -w[2].imag]], [u, v])
        want = ab[0] * w.real - ab[1] * w.imag
        assert np.allclose(n.evaluate(u, v), want, rtol=1e-9, atol=1e-13)
    higher = n.exps.sum(axis=1) > 1
    assert np.max(np.abs(n.coef[:, higher])) < 1e-9


def pwc_flow(y):
    """quarter-car-pwc in compression (branch 0), by hand."""
    x1, x2, v1, v2 = y
    U, V = x1 - x2, v1 - v2
    f = 55000 * U + 5.5e6 * U**3 + 1000 * V + 4000 * V**3
    return np.array([v1, v2, -f / M, (f - KT * x2) / m])


def invariance_error(n, amp):
    """max over a circle of |d/dt (slave) - (slave rate)| with d/dt by the chain rule through
    central differences of evaluate(u, v), and the flow written by hand."""
    worst = 0.0
    om = n.omega
    for th in np.linspace(0, 2 * np.pi, 24, endpoint=False):
        u, v = amp * np.cos(th), amp * om * np.sin(th)
        y = n.evaluate(u, v)
        f = pwc_flow(y)
        hu, hv = 1e-7 * amp, 1e-7 * amp * om
        du = (n.evaluate(u + hu, v) - n.evaluate(u - hu, v)) / (2 * hu)
        dv = (n.evaluate(u, v + hv) - n.evaluate(u, v - hv)) / (2 * hv)
        ydot = du * f[0] + dv * f[2]  # u' = x1', v' = x1''
        err = np.abs(ydot - f)
        worst = max(worst, err[1] / om, err[3] / om**2)  # x2 row in m, x2' row in m
    return worst


def test_nnm_invariance_by_finite_differences():
    """A series to degree K leaves an invariance error of order amp^(K + 2) (the first
    neglected term of the velocity row); it must halve like that and fall with the order."""
    model = jounce.Model.preset("quarter-car-pwc")
    prev = np.inf
    for order in (3, 5, 7):
        n = jounce.nnm(model, order=order)
        big, small = invariance_error(n, 0.02), invariance_error(n, 0.01)
        assert abs(np.log2(big / small) - (order + 2)) < 0.7, order
        assert big < 0.05 * prev
        prev = big


def test_full_car_against_solve_ivp():
    """The docs' timing script's hand-written full car (solve_ivp with one event per damper)
    finds the same switches at the same times and ends in the same state."""
    import os
    import sys

    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "examples"))
    import vs_solve_ivp as peer

    y0 = np.zeros(14)
    y0[0], y0[2] = 0.1, 0.02  # heave and roll: the four dampers switch at different times
    times, guards, yend, _ = peer.solve_scipy(y0, 3.0, 1e-11, 1e-13)
    r = jounce.simulate(jounce.Model.preset("full-car-pwl"), ic=y0, t_end=3, dt_out=0,
                        rtol=1e-11, atol=1e-13)
    assert len(r.events) == len(times) > 20
    assert np.max(np.abs(r.events.t - times)) < 1e-8
    order_j = sorted(zip(np.round(r.events.t, 7), r.events.guard_index))
    order_s = sorted(zip(np.round(times, 7), guards))
    assert order_j == order_s
    assert np.max(np.abs(r.stats["final_state"] - yend)) < 1e-8

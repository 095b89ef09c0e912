#!/usr/bin/python3
"""The quarter car with switched semi-active dampers over an ISO 8608 class C road at 20 m/s,
against an independent SciPy event integration of the hybrid system.

The road: jounce's own ISO 8608 class C road (iso8608:class=C,seed=7, checked against the
standard's PSD by road_psd.py) sampled by road_dump every 5 cm over the first 50 m, shifted
so that r(0) = 0 (a constant: the PSD is unchanged), and written to a road file; jounce reads
that file (--road file:path=...) and this script interpolates the same knots linearly, so
both integrate exactly the same road. Every knot is a kink of r, so both integrate knot to
knot (jounce stops at every knot as well).

The model, written out here (body M on a spring k and the damper over the wheel m, the wheel
on a tyre kt; U = x1 - x2, V = x1' - x2', tyre force kt (x2 - r)):
  M x1'' = -k U - F,  m x2'' = k U + F - kt (x2 - r),  F = c V
with, per law (guards g, located as events of their own):
  passive          c = 2000 N s/m, no guard
  skyhook          c = c_max where W V > 0, else c_min, W = x1'     g = W, V
  groundhook       the same with W = -x2'                           g = W, V
  clipped-skyhook  c = clip(c_sky W / V, c_min, c_max), W = x1'     g = V, c_sky W - c_min V,
                   (F = c_sky W between the clips)                      c_sky W - c_max V
The on-off laws slide on W = 0 where the flows of both sides point into it (Filippov): W' = 0
there, the damper force is whatever keeps it so, and the motion leaves where that force reaches
c_min V or c_max V (a third guard). In every state the flow is affine in the state and the
road (linear between knots), so the reference is the exact solution, a matrix exponential per
piece (no ODE integrator), with each guard located by Brent's method on it. (Checked once by
hand: a tanh regularisation of the on-off law, integrated by Radau, approaches this
reference linearly in its width: 7e-7, 9e-8, 1e-8 m at t = 1 s for widths 1e-5 .. 1e-7 m/s.)
jounce's trajectory must agree to 1e-7 m at every output point and every switch time of its
events file to 1e-8 s, in the same number.

usage: semiactive_road.py JOUNCE ROAD_DUMP [LAW ...]   (default: all four laws)
"""
import os
import sys
import tempfile

import numpy as np

import exact_hybrid
import peer_run

M, m, KT, K = 592.25, 108.5, 258000.0, 55000.0
C_PASSIVE = 2000.0
C_MIN, C_MAX, C_SKY = 300.0, 3000.0, 2500.0
# the body starts moving up at 5 cm/s, the wheel down at 2 cm/s: every guard has a sign at t = 0
X1_DOT0, X2_DOT0 = 0.05, -0.02
TOL_X, TOL_T = 1e-7, 1e-8

# rows on the state y = [x1, x2, x1', x2']
ROW_BODY = np.array([0.0, 0.0, 1.0, 0.0])
ROW_WHEEL = np.array([0.0, 0.0, 0.0, 1.0])
ROW_V = np.array([0.0, 0.0, 1.0, -1.0])
ROW_U = np.array([1.0, -1.0, 0.0, 0.0])


class Law:
    """A damper law as a hybrid system of its own: a discrete state, guards g(y, r) (r the road
    height under the tyre), the force F = f . y + fr r in each state (affine: the exact
    solution is a matrix exponential), and what a crossing of guard i does."""
    guards = ()

    def init(self, y):
        return tuple(1 if g(y, 0.0) >= 0 else -1 for g in self.guards)

    def active(self, st):
        return [True] * len(self.guards)

    def side(self, st, i):
        return st[i]  # the sign guard i has in state st


class Passive(Law):
    def force(self, st):
        return C_PASSIVE * ROW_V, 0.0

    def cross(self, st, i, y, r):
        raise AssertionError


class OnOff(Law):
    """c_max where W V > 0, else c_min; W = ROW_W . y. On W = 0 where both sides' flows point
    into the surface the motion slides on it (Filippov): W' = 0, the damper force the lam that
    keeps it so, lam = (ROW_W . a_o) / d with a_o the accelerations without the damper and
    d = ROW_W . M^-1 B^T; it leaves where lam reaches c_min V or c_max V (guard 2 changes sign,
    -(lam - c_min V)(lam - c_max V) >= 0 while sliding), to the side whose force that is."""

    def __init__(self, w):
        self.w = w
        self.d = w[2] / M - w[3] / m
        self.guards = (lambda y, r: float(self.w @ y), lambda y, r: float(ROW_V @ y),
                       lambda y, r: self.slide_margin(y, r))

    def init(self, y):
        return (1 if self.w @ y >= 0 else -1, 1 if ROW_V @ y >= 0 else -1, 0)

    def active(self, st):
        return [not st[2], True, bool(st[2])]

    def side(self, st, i):
        return 1 if i == 2 else st[i]  # the margin is >= 0 while sliding

    def lam(self):
        # accelerations without the damper: x1'' = -K U / M, x2'' = (K U - KT x2 + KT r) / m
        a1, a2 = -K * ROW_U / M, (K * ROW_U - KT * np.array([0, 1.0, 0, 0])) / m
        return (self.w[2] * a1 + self.w[3] * a2) / self.d, self.w[3] * KT / m / self.d

    def slide_margin(self, y, r):
        f, fr = self.lam()
        F, V = float(f @ y) + fr * r, float(ROW_V @ y)
        return -(F - C_MIN * V) * (F - C_MAX * V)

    def force(self, st):
        if st[2]:
            return self.lam()
        return (C_MAX if st[0] == st[1] else C_MIN) * ROW_V, 0.0

    def cross(self, st, i, y, r):
        sw, sv, sl = st
        if i == 1:
            return (sw, -sv, sl)
        if i == 2:  # leaving the surface, to the side whose force lam has reached
            f, fr = self.lam()
            F, V = float(f @ y) + fr * r, float(ROW_V @ y)
            to_max = abs(F - C_MAX * V) < abs(F - C_MIN * V)
            return (sv if to_max else -sv, sv, 0)
        new = (-sw, sv, 0)
        if sign_rate(self, new, i, y, r) * new[0] < 0:  # pushed back as well: sliding
            return (sw, sv, 1)
        return new


class Clipped(Law):
    """c = clip(c_sky W / V, c_min, c_max): F = c_min V, c_sky W or c_max V by the signs of
    V, c_sky W - c_min V and c_sky W - c_max V (continuous in the state)."""

    def __init__(self, w):
        self.w = w
        rows = (ROW_V, C_SKY * w - C_MIN * ROW_V, C_SKY * w - C_MAX * ROW_V)
        self.guards = tuple((lambda a: lambda y, r: float(a @ y))(a) for a in rows)

    def force(self, st):
        lo, hi = (st[1] < 0, st[2] > 0) if st[0] > 0 else (st[1] > 0, st[2] < 0)
        if lo:
            return C_MIN * ROW_V, 0.0
        if hi:
            return C_MAX * ROW_V, 0.0
        return C_SKY * self.w, 0.0

    def cross(self, st, i, y, r):
        return tuple(-v if k == i else v for k, v in enumerate(st))


def sign_rate(law, st, i, y, r):
    """d/dt of guard i (linear in the velocities) along the flow of state st."""
    a = augmented(law, st, r, 0.0) @ np.concatenate([y, [0.0, 1.0]])
    h = 1e-7
    return (law.guards[i](y + h * a[:4], r) - law.guards[i](y, r)) / h


LAWS = {
    "passive": ("[damper]\nlaw = linear\nc = %r\n" % C_PASSIVE, Passive()),
    "skyhook": ("[damper]\nlaw = skyhook\nc_min = %r\nc_max = %r\n" % (C_MIN, C_MAX),
                OnOff(ROW_BODY)),
    "groundhook": ("[damper]\nlaw = groundhook\nc_min = %r\nc_max = %r\n" % (C_MIN, C_MAX),
                   OnOff(-ROW_WHEEL)),
    "clipped-skyhook": ("[damper]\nlaw = clipped-skyhook\nc_min = %r\nc_max = %r\nc_sky = %r\n"
                        % (C_MIN, C_MAX, C_SKY), Clipped(ROW_BODY)),
}

MODEL = """[model]
type = quarter-car
[body]
mass = %r
[wheel]
mass = %r
[tyre]
stiffness = %r
[spring]
law = linear
k1 = %r
""" % (M, m, KT, K)


def augmented(law, st, r0, rd):
    """The flow of state st on one road piece as w' = A w, w = [y, tau, 1], t = t_a + tau:
    the force F = f . y + fr r and the road r = r0 + rd tau are both linear, so the flow is
    affine and its solution is exactly expm(A tau) w(0)."""
    f, fr = law.force(st)
    A = np.zeros((6, 6))
    A[0, 2] = A[1, 3] = 1.0
    A[2, :4] = (-K * ROW_U - f) / M
    A[3, :4] = (K * ROW_U + f - KT * np.array([0, 1.0, 0, 0])) / m
    A[2, 4], A[2, 5] = -fr * rd / M, -fr * r0 / M
    A[3, 4], A[3, 5] = (fr + KT) * rd / m, (fr + KT) * r0 / m
    A[4, 5] = 1.0
    return A


def reference(ks, kr, law):
    """Exact solution (exact_hybrid.solve): the state at the grid points and the switch
    times."""
    y0 = np.array([0.0, 0.0, X1_DOT0, X2_DOT0])

    def guards(st, r0, rd):
        act = law.active(st)
        return [(i, (lambda w, g=g: g(w[:4], r0 + rd * w[4])), law.side(st, i))
                for i, g in enumerate(law.guards) if act[i]]

    def cross(st, i, w, r, rd):
        st = law.cross(st, i, w[:4], r)
        # a guard of a sign must be left into the new sign (else: an unhandled slide)
        if not isinstance(law, OnOff) or i == 1:
            if sign_rate(law, st, i, w[:4], r) * st[i] < 0:
                raise RuntimeError("sliding mode on guard %d" % i)
        return st, w

    out, switches = exact_hybrid.solve(ks, kr, y0, law.init(y0),
                                       lambda st, r0, rd: augmented(law, st, r0, rd), guards,
                                       cross)
    return out, [t for t, _ in switches]


def main():
    jounce, dump = sys.argv[1], sys.argv[2]
    laws = sys.argv[3:] or list(LAWS)
    fails = 0
    with tempfile.TemporaryDirectory() as tmp:
        ks, kr, road_path, rms = exact_hybrid.road(dump, tmp)
        for name in laws:
            text, law = LAWS[name]
            model_path = os.path.join(tmp, name + ".ini")
            with open(model_path, "w") as f:
                f.write(MODEL + text)
            ref, switches = reference(ks, kr, law)
            for integ in ("auto", "cvode-bdf-klu"):
                rows, evs = exact_hybrid.run_jounce(jounce, model_path, road_path, tmp, integ,
                                                    {"x1_dot": X1_DOT0, "x2_dot": X2_DOT0})
                if rows is None:
                    fails += 1
                    continue
                evs = [t for t, _ in evs]
                err, seen = peer_run.max_error(rows, ref, ("x1", "x2"))
                peak = max(abs(float(row["x1"])) for row in rows)
                nsw = min(len(evs), len(switches))
                terr = max([abs(a - b) for a, b in zip(evs[:nsw], switches[:nsw])] or [0.0])
                ok = (err <= TOL_X and seen == len(exact_hybrid.GRID) and peak > 1e-3 and
                      len(evs) == len(switches) and terr <= TOL_T and
                      (name == "passive" or len(switches) > 10))
                print("%-16s %-13s max |x - ref| = %.3g m over %d points (peak x1 %.4f m, "
                      "road rms %.4f m); %d switches (reference %d), max |t - ref| = %.3g s %s"
                      % (name, integ, err, seen, peak, rms, len(evs), len(switches), terr,
                         "ok" if ok else "FAIL"))
                fails += not ok
    return peer_run.verdict("semiactive_road", fails)


if __name__ == "__main__":
    sys.exit(main())

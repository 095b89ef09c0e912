#!/usr/bin/python3
"""On-off skyhook dampers in one model with dry friction and rigid stops (issue 15/12: one
constrained-flow layer), against an independent exact solution of the hybrid system.

Two models, each over the first 50 m of jounce's ISO 8608 class C road (seed 7, sampled every
5 cm and read back as a file road, as in semiactive_road.py) at 20 m/s for 2 s:

  payload   three masses, a payload s (300 kg) on a mount to the body b (spring 20000 N/m and
            dry friction F = 100 N, F_s = 1000 N), the body on the suspension to the wheel w (spring
            55000 N/m, on-off skyhook c_min 300, c_max 3000 on W = b'), the wheel on the tyre
            (258000 N/m) on the road. While the mount sticks (its V = s' - b' = 0) and the
            skyhook slides (W = b' = 0) at once (once in this run), their two forces are solved
            together: the payload rides on the body, and the body's velocity stays 0.
  bumpstop  the quarter car (body 592.25 kg, wheel 108.5 kg) with the skyhook and a rigid
            compression stop on the suspension, gap 1.5 cm, restitution 0 (a plastic impact;
            the stop then holds the suspension while its force pushes the body up). While held,
            V = 0 and the on-off force is 0 on both sides of W = 0, so nothing slides there.
            (An impact while the skyhook slides would end the sliding, W jumping off 0; this
            run has none. A smaller gap gives releases followed within 1e-5 s by a grazing
            re-impact, whose time no guard resolves to 1e-8 s: the body separates by 1e-10 m.)

The reference is written from the physics, not from jounce: x'' = M^-1 (-sum_e B_e^T F_e) with
each element force affine in the state and the road (linear between knots), plus the forces f
of the active constraints (stuck friction V = 0, a held stop U fixed, a sliding skyhook W = 0),
solved together from C M^-1 B^T f = C a0 with C their kept rows and B their elements' rows; so
every discrete state has an affine flow and each piece is a matrix exponential (no ODE
integrator), its guards located by Brent's method on the exact solution. The rules: a skyhook
whose W crosses 0 slides where the new side's flow points back (Filippov), and leaves where its
force reaches c_min V or c_max V, to that side; friction sticks where V reaches 0 and the
force holding it is within F_s, and slips the way that force pushes once it exceeds F_s; a
plastic impact removes the suspension's relative velocity by an impulse along M^-1 B^T
(together with the stuck elements', which keep V = 0), and the stop holds while its force
pushes the element away from it. jounce's trajectory must agree to 1e-7 m at every output
point and its switch times to 1e-8 s, in the same number, under `auto` and `cvode-bdf-klu`.

usage: constraint_mixed.py JOUNCE ROAD_DUMP [MODEL ...]   (default: both)
"""
import os
import sys
import tempfile

import numpy as np

import exact_hybrid
import peer_run

C_MIN, C_MAX = 300.0, 3000.0
TOL_X, TOL_T = 1e-7, 1e-8
H_SAMPLE = 2.5e-4  # guard sampling of the reference, s


class Model:
    """Masses, elements (row B over the coordinates, spring k, road coefficient rc: U = B x + rc
    r), one skyhook (element, reference row R), optional friction (element, F, F_s) and an
    optional compression stop (element, gap)."""

    def __init__(self, names, masses, elements, sky, friction=None, stop=None):
        self.names, self.M = names, np.array(masses)
        self.n = len(masses)
        self.el = elements  # name -> (B, k, rc)
        self.sky, self.fric, self.stop = sky, friction, stop

    # ---- rows over the augmented state w = [x, v, tau, 1] (road r = r0 + rd tau) ----
    def u_row(self, e, r0, rd):
        B, _, rc = self.el[e]
        n = self.n
        w = np.zeros(2 * n + 2)
        w[:n] = B
        w[2 * n], w[2 * n + 1] = rc * rd, rc * r0
        return w

    def v_row(self, e, rd):
        B, _, rc = self.el[e]
        n = self.n
        w = np.zeros(2 * n + 2)
        w[n:2 * n] = B
        w[2 * n + 1] = rc * rd
        return w

    def w_row(self):
        w = np.zeros(2 * self.n + 2)
        w[self.n:2 * self.n] = self.sky[1]
        return w

    def constraints(self, st):
        """The active constraints of state st: (kept row C, element whose force carries it)."""
        out = []
        if self.fric and st["fric"] == 0:
            out.append((self.el[self.fric[0]][0], self.fric[0], "fric"))
        if self.stop and st["stop"] == "held":
            out.append((self.el[self.stop[0]][0], self.stop[0], "stop"))
        if st["slide"]:
            out.append((self.sky[1], self.sky[0], "sky"))
        return out

    def flow(self, st, r0, rd):
        """The accelerations (n rows over w) and the constraint forces (rows over w) of st."""
        n = self.n
        a = np.zeros((n, 2 * n + 2))
        for e, (B, k, rc) in self.el.items():
            F = k * self.u_row(e, r0, rd)
            if e == self.sky[0] and not st["slide"]:
                F = F + (C_MAX if st["sw"] == st["sv"] else C_MIN) * self.v_row(e, rd)
            if self.fric and e == self.fric[0] and st["fric"] != 0:
                F = F.copy()
                F[2 * n + 1] += self.fric[1] * st["fric"]
            a -= np.outer(B / self.M, F)
        cons = self.constraints(st)
        forces = {}
        if cons:
            C = np.array([c for c, _, _ in cons])
            Bf = np.array([self.el[e][0] for _, e, _ in cons])
            A = C @ np.diag(1.0 / self.M) @ Bf.T
            lam = np.linalg.solve(A, C @ a)  # element forces, a -= M^-1 B^T lam
            a = a - np.diag(1.0 / self.M) @ Bf.T @ lam
            for (_, _, what), row in zip(cons, lam):
                forces[what] = row
        return a, forces

    def augmented(self, st, r0, rd):
        n = self.n
        a, _ = self.flow(st, r0, rd)
        A = np.zeros((2 * n + 2, 2 * n + 2))
        A[:n, n:2 * n] = np.eye(n)
        A[n:2 * n] = a
        A[2 * n, 2 * n + 1] = 1.0
        return A

    # ---- guards: (name, function of (w, r0, rd), side it must keep) ----
    def guards(self, st, r0, rd):
        out = []
        _, forces = self.flow(st, r0, rd)
        e = self.sky[0]
        vrow = self.v_row(e, rd)
        if not (self.stop and st["stop"] == "held" and self.stop[0] == e):
            out.append(("V", lambda w: float(vrow @ w), st["sv"]))  # (held: V is 0)
        if st["slide"]:
            out.append(("margin", lambda w: self.margin(forces, w, rd), 1))
        else:
            wrow = self.w_row()
            out.append(("W", lambda w: float(wrow @ w), st["sw"]))
        if self.fric:
            fe = self.fric[0]
            if st["fric"] == 0:
                f = forces["fric"]
                out.append(("stick", lambda w: self.fric[2] - abs(float(f @ w)), 1))
            else:
                fv = self.v_row(fe, rd)
                out.append(("slip", lambda w: float(fv @ w), st["fric"]))
        if self.stop:
            se = self.stop[0]
            if st["stop"] == "held":
                f = forces["stop"]
                out.append(("hold", lambda w: -float(f @ w), 1))
            else:
                ur = self.u_row(se, r0, rd)
                out.append(("impact", lambda w: float(ur @ w) + self.stop[1], 1))
        return out

    def rate(self, st, row, w, r0, rd):
        a, _ = self.flow(st, r0, rd)
        return float(row[self.n:2 * self.n] @ (a @ w))

    def impulse(self, st, w):
        """The plastic impact: the stop's V to 0, every stuck element's V kept at 0, by one
        impulse along M^-1 B^T of the elements involved."""
        n = self.n
        rows = [self.el[self.stop[0]][0]]
        if self.fric and st["fric"] == 0:
            rows.append(self.el[self.fric[0]][0])
        Bm = np.array(rows)
        v = w[n:2 * n]
        G = Bm @ np.diag(1.0 / self.M) @ Bm.T
        z = np.linalg.solve(G, Bm @ v)
        w = w.copy()
        w[n:2 * n] = v - np.diag(1.0 / self.M) @ Bm.T @ z
        return w

    def margin(self, forces, w, rd):
        lam, V = float(forces["sky"] @ w), float(self.v_row(self.sky[0], rd) @ w)
        return -(lam - C_MIN * V) * (lam - C_MAX * V)

    def leave(self, st, forces, w, rd):
        """The skyhook leaves W = 0 to the side whose force its force lam reached."""
        lam, V = float(forces["sky"] @ w), float(self.v_row(self.sky[0], rd) @ w)
        to_max = abs(lam - C_MAX * V) < abs(lam - C_MIN * V)
        return dict(st, sw=st["sv"] if to_max else -st["sv"], slide=0)

    def cross(self, st, name, w, r0, rd):
        st = dict(st)
        if name == "V":
            st["sv"] = -st["sv"]
        elif name == "W":
            st["sw"] = -st["sw"]
            if self.rate(st, self.w_row(), w, r0, rd) * st["sw"] < 0:  # pushed back: slides
                st["slide"] = 1
        elif name == "margin":
            st = self.leave(st, self.flow(st, r0, rd)[1], w, rd)
        elif name == "slip":  # V reached 0: sticks if the force that holds it is within F_s
            st["fric"] = 0
            _, forces = self.flow(st, r0, rd)
            f = float(forces["fric"] @ w)
            if abs(f) > self.fric[2]:
                st["fric"] = 1 if f > 0 else -1
        elif name == "stick":
            _, forces = self.flow(st, r0, rd)
            st["fric"] = 1 if float(forces["fric"] @ w) > 0 else -1
        elif name == "hold":
            st["stop"] = "free"
        elif name == "impact":
            w = self.impulse(st, w)
            if st["slide"]:  # the impact moves W off 0: the skyhook leaves to that side
                W = float(self.w_row() @ w)
                st["slide"], st["sw"] = 0, (1 if W > 0 else -1)
            held = dict(st, stop="held")
            _, forces = self.flow(held, r0, rd)
            if -float(forces["stop"] @ w) >= 0:  # the stop's force pushes the body up: held
                st["stop"] = "held"
        return self.admissible(st, w, r0, rd), w

    def admissible(self, st, w, r0, rd):
        """After any switch every held force must be admissible again (a switch elsewhere
        makes the force that holds an element jump): a stuck element whose force now exceeds
        F_s slips the way it pushes, a stop that would pull lets go."""
        for _ in range(3):
            _, forces = self.flow(st, r0, rd)
            if "fric" in forces and abs(float(forces["fric"] @ w)) > self.fric[2]:
                st = dict(st, fric=1 if float(forces["fric"] @ w) > 0 else -1)
            elif "stop" in forces and -float(forces["stop"] @ w) < 0:
                st = dict(st, stop="free")
            elif "sky" in forces and self.margin(forces, w, rd) < 0:
                st = self.leave(st, forces, w, rd)
            else:
                return st
        raise RuntimeError("no admissible set of held elements")


def initial_state(model, w):
    e = model.sky[0]
    V = float(model.v_row(e, 0.0) @ w)
    W = float(model.w_row() @ w)
    st = {"sv": 1 if V >= 0 else -1, "sw": 1 if W >= 0 else -1, "slide": 0, "stop": "free"}
    if model.fric:
        Vf = float(model.v_row(model.fric[0], 0.0) @ w)
        st["fric"] = 1 if Vf > 0 else -1
    return st


def reference(model, ks, kr):
    """The exact solution (exact_hybrid.solve): positions at the grid points, the switches
    (t, guard) and how many times the skyhook came to slide while the friction stuck."""
    w0 = np.zeros(2 * model.n)
    for key, val in model.ic.items():
        w0[model.n + model.names.index(key[:-4])] = val
    joint = [0]

    def cross(st, key, w, r, rd):
        st, w = model.cross(st, key, w, r, rd)
        joint[0] += bool(st["slide"] and st.get("fric") == 0)
        return st, w

    st0 = initial_state(model, np.concatenate([w0, [0.0, 1.0]]))
    out, switches = exact_hybrid.solve(ks, kr, w0, st0, model.augmented,
                                       model.guards, cross, simultaneous=1e-9)
    return {t: y[:model.n] for t, y in out.items()}, switches, joint[0]


def models():
    kt, k, M, m = 258000.0, 55000.0, 592.25, 108.5
    sky = "k1 = %r; damper = skyhook; c_min = %r; c_max = %r; reference = b" % (k, C_MIN, C_MAX)
    tyre = ("tyre", "between = w road; k1 = %r" % kt)
    seat = Model(["s", "b", "w"], [300.0, M, m],
                 {"mount": (np.array([1.0, -1.0, 0.0]), 20000.0, 0.0),
                  "suspension": (np.array([0.0, 1.0, -1.0]), k, 0.0),
                  "tyre": (np.array([0.0, 0.0, 1.0]), kt, -1.0)},
                 sky=("suspension", np.array([0.0, 1.0, 0.0])), friction=("mount", 100.0, 1000.0))
    seat.ini = peer_run.network([("s", 300.0), ("b", M), ("w", m)],
                                [("mount", "between = s b; k1 = 20000; friction = 100; "
                                           "friction_static = 1000"),
                                 ("suspension", "between = b w; " + sky), tyre])
    seat.ic = {"s_dot": 0.3, "b_dot": 0.05, "w_dot": -0.02}
    bump = Model(["b", "w"], [M, m],
                 {"suspension": (np.array([1.0, -1.0]), k, 0.0),
                  "tyre": (np.array([0.0, 1.0]), kt, -1.0)},
                 sky=("suspension", np.array([1.0, 0.0])), stop=("suspension", 0.015))
    bump.ini = peer_run.network([("b", M), ("w", m)],
                                [("suspension", "between = b w; " + sky +
                                  "; gap_compression = 0.015; restitution = 0"), tyre])
    bump.ic = {"b_dot": -0.3, "w_dot": 0.1}
    return {"payload": seat, "bumpstop": bump}


def distinct(times):
    """Event times with the rows of one switch (several guards at once) counted once, and a
    switch within 1e-7 s of the one before it taken as part of it: where a stop lets go its
    force has fallen to 0 continuously, so V leaves 0 quadratically and jounce's guard band
    (atol times the guard's gradient) sees the damper's V = 0 switch some 2e-8 s after the
    release the reference puts it at."""
    out, last = [], -1.0
    for t in sorted(times):
        if t - last > 1e-7:
            out.append(t)
        last = t
    return out


def main():
    jounce, dump = sys.argv[1], sys.argv[2]
    all_models = models()
    chosen = sys.argv[3:] or list(all_models)
    # what each run is here for: the switches it must contain
    need = {"payload": ("stick", "margin"), "bumpstop": ("impact", "hold", "margin")}
    fails = 0
    with tempfile.TemporaryDirectory() as tmp:
        ks, kr, road_path, _ = exact_hybrid.road(dump, tmp)
        for name in chosen:
            model = all_models[name]
            model_path = os.path.join(tmp, name + ".ini")
            with open(model_path, "w") as f:
                f.write(model.ini)
            ref, switches, joint = reference(model, ks, kr)
            counts = {}
            for _, key in switches:
                counts[key] = counts.get(key, 0) + 1
            want = distinct([t for t, _ in switches])
            covered = all(counts.get(k, 0) > 0 for k in need[name])
            covered = covered and (name != "payload" or joint > 0)  # slides while stuck
            for integ in ("auto", "cvode-bdf-klu"):
                rows, evs = exact_hybrid.run_jounce(jounce, model_path, road_path, tmp, integ,
                                                    model.ic)
                if rows is None:
                    fails += 1
                    continue
                err, seen = peer_run.max_error(rows, ref, model.names)
                got = distinct([t for t, _ in evs])
                nsw = min(len(got), len(want))
                terr = max([abs(a - b) for a, b in zip(got[:nsw], want[:nsw])] or [0.0])
                ok = (err <= TOL_X and seen == len(exact_hybrid.GRID) and len(got) == len(want)
                      and terr <= TOL_T and covered)
                print("%-9s %-13s max |x - ref| = %.3g m over %d points; %d switches (reference "
                      "%d: %s; %d entries into sliding while stuck), max |t - ref| = %.3g s %s"
                      % (name, integ, err, seen, len(got), len(want),
                         ", ".join("%s %d" % kv for kv in sorted(counts.items())), joint, terr,
                         "ok" if ok else "FAIL"))
                fails += not ok
    return peer_run.verdict("constraint_mixed", fails)


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""The static tyre loads and lift-off deflections that docs/models.md quotes, from a model's
parameters (`jounce show`) by the page's formulas, and jounce's own lift-off point bracketed.

The full car: P_front = M g l2 / (2 (l1 + l2)) + m_front g, P_rear = M g l1 / (2 (l1 + l2)) +
m_rear g (the lever rule on the wheelbase); the quarter car: P = (M + m) g; a tyre lifts at
x = P / c_t above equilibrium. jounce is then started with that wheel at 0.999 and 1.001 of
the lift deflection: the start rule must put its tyre on the road and lifted, respectively
(the tyre's bit of the start branch), so the deflection printed is jounce's, not only the
page's arithmetic.
Usage: tyre_lift.py PATH/TO/jounce MODEL
"""
import configparser
import subprocess
import sys


def run(jounce, *args):
    return subprocess.run([jounce, *args], check=True, capture_output=True, text=True).stdout


def start_branch(jounce, model, state, x):
    out = run(jounce, "simulate", "--model", model, "--set", "tyre.contact=unilateral",
              "--ic", "%s=%.17g" % (state, x), "--t-end", "1e-6")
    return int(next(l for l in out.split("\n") if l.startswith("branch ")).split()[1])


def main():
    jounce, model = sys.argv[1], sys.argv[2]
    ini = configparser.ConfigParser(inline_comment_prefixes=(";",))
    ini.read_string(run(jounce, "show", "--model", model, "--set", "tyre.contact=unilateral"))
    g, ct = float(ini["tyre"]["gravity"]), float(ini["tyre"]["stiffness"])
    if ini["model"]["type"] == "quarter-car":
        wheels = [("wheel", "x2", (float(ini["body"]["mass"]) + float(ini["wheel"]["mass"])) * g)]
    else:
        M = float(ini["body"]["mass"])
        l1, l2 = float(ini["geometry"]["l1"]), float(ini["geometry"]["l2"])
        wheels = [("front", "x1", M * g * l2 / (2 * (l1 + l2)) + float(ini["front"]["unsprung_mass"]) * g),
                  ("rear", "x3", M * g * l1 / (2 * (l1 + l2)) + float(ini["rear"]["unsprung_mass"]) * g)]
    ok = True
    print("gravity %g m/s^2" % g)
    for name, state, P in wheels:
        lift = P / ct
        below = start_branch(jounce, model, state, 0.999 * lift)
        above = start_branch(jounce, model, state, 1.001 * lift)
        # the tyres' bits come after any damper's; the presets' full car has linear dampers, so
        # x1's tyre is bit 0 and x3's bit 2; the quarter car's linear-damper preset bit 0
        bit = {"x1": 0, "x2": 0, "x3": 2}[state]
        on, off = not below >> bit & 1, bool(above >> bit & 1)
        ok = ok and on and off
        print("%s: static load %.2f kN, lifts at %.1f mm; jounce: %s at 0.999 of it, %s at 1.001"
              % (name, P / 1000, lift * 1000, "on the road" if on else "LIFTED",
                 "lifted" if off else "ON THE ROAD"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env bash
# Issue 15 items 2, 3 and 8 through the command line: the model keys of rigid stops and dry
# friction and their refusals (exit 2, one line naming the key), a start beyond a stop, the
# bounce sequence and the stick of the closed forms through `simulate --events`, the linear
# modes of held branches against closed forms, and the NNM analyses that do not apply.
# Usage: hybrid.sh PATH/TO/jounce
set -u
J=$(realpath "$1")
. "$(dirname "$0")/expect.sh"
scratch
# one mass on an element s to the ground, k = 4 pi^2 (w = 2 pi, half-period 0.5 s), and the
# stop or friction keys given
one_mass() {
  local f=$1
  shift
  printf '[model]\ntype = network\n[mass.x]\nmass = 1\n[element.s]\nbetween = x ground\n' > "$f"
  printf 'k1 = 39.47841760435743\n' >> "$f"
  printf '%s\n' "$@" >> "$f"
}
one_mass drop.ini "gap_compression = 0" "restitution = 0.5" "stop_preload = 9.81"
one_mass coulomb.ini "friction = 1" "friction_static = 1.5"
cat > chain.ini <<'INI'
[model]
type = network
[mass.a]
mass = 1
[mass.b]
mass = 2
[element.ga]
between = a ground
k1 = 100
friction = 2
friction_static = 2.5
[element.ab]
between = a b
k1 = 50
friction = 1.5
friction_static = 2
[element.gb]
between = b ground
k1 = 30
INI
sim() { "$J" simulate --t-end 0.1 --model "$@"; }

# ---- keys and their refusals ----------------------------------------------------------------
expect 2 "element.s.friction_static=2: friction_static needs friction" -- sim drop.ini --set element.s.friction_static=2
expect 2 "element.s.friction_static=0.5: 0.5 is below friction = 1" -- sim coulomb.ini --set element.s.friction_static=0.5
expect 2 "element.s.friction=-1: -1 is out of range: allowed > 0" -- sim coulomb.ini --set element.s.friction=-1
expect 2 "element.s.gap=0.1: give gap \(both sides\) or gap_compression / gap_rebound, not both" -- sim drop.ini --set element.s.gap=0.1
expect 2 "element.s.restitution=1: 1 is out of range: allowed 0 <= e < 1" -- sim drop.ini --set element.s.restitution=1
expect 2 "element.s.gap_rebound=0.1: a stop needs a stop spring .*, or restitution for a rigid stop" -- sim coulomb.ini --set element.s.gap_rebound=0.1
expect 2 "element.s.stop_preload=1: stop_preload is a rigid stop's: it needs restitution" -- sim coulomb.ini --set element.s.stop_preload=1
expect 2 "element.s.gap=0.1: gap \(both sides\) is a rigid stop's: it needs restitution" -- sim coulomb.ini --set element.s.gap=0.1
expect 2 "element.s.restitution=0.5: restitution needs a gap" -- sim coulomb.ini --set element.s.restitution=0.5
expect 2 "stop_preload.*needs gap_compression = 0" -- sim drop.ini --set element.s.gap_compression=0.01
expect 2 "element s already has a stop or dry friction \(one per element" -- sim drop.ini --set element.s.friction=1
expect 2 "^jounce: error: --ic: the initial state puts element s beyond its compression stop \(U = -0.1 m, the stop at 0 m\)" -- sim drop.ini --ic x=-0.1
expect 2 "suspension.friction_static=1: .* below friction" -- "$J" simulate --t-end 0.1 --model quarter-car-linear --set suspension.friction=10 --set suspension.friction_static=1
expect 2 "suspension.bogus=1: unknown key.*allowed here: friction, friction_static" -- "$J" simulate --t-end 0.1 --model quarter-car-linear --set suspension.bogus=1

# ---- runs: the events of the closed forms ----------------------------------------------------
"$J" simulate --model drop.ini --ic x=0.1 --t-end 1 --rtol 1e-12 --atol 1e-13 --events d.csv > /dev/null &&
/usr/bin/python3 - d.csv <<'PY' && ok || bad "drop: bounces and accumulation against the closed form"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
m, k, P, e, x0 = 1.0, 4 * math.pi**2, 9.81, 0.5, 0.1
w, d = math.sqrt(k / m), P / k
t1 = math.acos(d / (x0 + d)) / w
v = (x0 + d) * w * math.sin(w * t1)
tc, t = [], t1
for j in range(len(rows)):
    tc.append(t)
    v *= e
    t += 2 / w * math.atan(v * w * m / P)
t_inf, vv = t1, (x0 + d) * w * math.sin(w * t1)
while vv > 1e-300:
    vv *= e
    t_inf += 2 / w * math.atan(vv * w * m / P)
assert all(r["guard"] == "s_stop" for r in rows), rows
for r, t in zip(rows[:-1], tc):
    assert abs(float(r["t"]) - t) < 1e-9, (r, t)
assert int(rows[-1]["from"]) == 2 and int(rows[-1]["to"]) == 3, rows[-1]
assert abs(float(rows[-1]["t"]) - t_inf) < 1e-9, (rows[-1], t_inf)
PY
# at loose tolerances the bounces below the guard band end in the tail too (no endless
# bouncing at the band's height): held at about the accumulation time
"$J" simulate --model drop.ini --ic x=0.1 --t-end 1 --rtol 1e-6 --atol 1e-6 --events dl.csv > /dev/null &&
  tail -1 dl.csv | awk -F, '$4 == 2 && $5 == 3 && $1 > 0.4237 && $1 < 0.4240 {ok = 1} END {exit !ok}' &&
  ok || bad "drop at atol 1e-6: held near 0.42385 s: $(tail -1 dl.csv)"
out=$("$J" simulate --model coulomb.ini --ic x=1 --t-end 12 --events c.csv) &&
  /usr/bin/python3 - c.csv <<'PY' && ok || bad "coulomb: turning points at n pi / w, stuck at the 19th"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 19, len(rows)
for n, r in enumerate(rows, 1):
    assert abs(float(r["t"]) - n * 0.5) < 1e-9, r
assert rows[-1]["to"] == "2", rows[-1]
PY
printf '%s\n' "$out" | grep -q "final state: x=-0.0374488 x_dot=0" && ok || bad "coulomb: final state $out"
"$J" sweep --job simulate --model chain.ini --sweep set.element.ga.friction=1:2:3 --ic a=0.2 --t-end 5 --out r.csv 2> /dev/null &&
  [ "$(grep -c ',ok,' r.csv)" = 3 ] && ok || bad "a sweep over the friction force runs"

# ---- modes of held branches (closed forms) and analyses that do not apply --------------------
# branch 8: ab stuck, a and b one body on k_ga + k_gb; branch 2: ga stuck, b alone on k_ab + k_gb
"$J" modes --model chain.ini --branch 8 | grep -qE "^1 +1\.0476[0-9]+ +6\.5828" && ok || bad "modes of branch 8: sqrt(130/3)"
"$J" modes --model chain.ini --branch 2 --damped --json | /usr/bin/python3 -c '
import json, math, sys
d = json.load(sys.stdin)
assert d["branch"] == 2, d
w = d["modes"][0]["omega"] if "omega" in d["modes"][0] else None
assert w is not None and abs(w - math.sqrt(40)) < 1e-9, d["modes"][0]' && ok || bad "modes --damped of branch 2: sqrt(40)"
# the full car with every suspension stuck (0xaa): the body and the wheels roll as one body on
# the tyres, w^2 = 2 c_t (d1^2 + d2^2) / (I_roll + 2 m_f d1^2 + 2 m_r d2^2)
"$J" modes --model full-car --set front.friction=200 --set rear.friction=200 --branch 0xaa --json |
  /usr/bin/python3 -c '
import json, math, sys
d = json.load(sys.stdin)
ct, d1, d2, Ir, mf, mr = 258000.0, 0.868, 0.837, 938.0, 77.0, 108.5
w = math.sqrt(2 * ct * (d1**2 + d2**2) / (Ir + 2 * mf * d1**2 + 2 * mr * d2**2))
modes = d["modes"]
assert len(modes) == 3, len(modes)
assert min(abs(m["omega"] - w) for m in modes) < 1e-9 * w, ([m["omega"] for m in modes], w)' &&
  ok || bad "full car, all suspensions stuck: the roll mode of one body on the tyres"
expect 2 "branch 10 holds every coordinate" -- "$J" modes --model chain.ini --branch 10
expect 2 "--branch 99: not a branch of this model \(0 .. 15" -- "$J" modes --model chain.ini --branch 99
expect 2 "NNM does not apply to a model with dry friction \(element ga\)" -- "$J" nnm --model chain.ini --nnm 1
expect 2 "NNM settling does not apply to a model with dry friction" -- "$J" settle --model chain.ini --nnm 1 --amp 0.1
expect 2 "the skeleton does not apply to a model with dry friction" -- "$J" skeleton --model chain.ini --nnm 1 --amp-max 0.1
expect 2 "NNM does not apply to a model with dry friction" -- "$J" rom --model chain.ini --nnm 1 --amp 0.01 --t-end 1
expect 2 "NNM does not apply to a model with a rigid stop \(element suspension\)" -- "$J" nnm --model quarter-car-linear --set suspension.gap=0.05 --set suspension.restitution=0.3 --nnm 1

# ---- held branches beyond 30 bits: N decoupled copies on their own springs and dampers to the
# ground, each with an item in turn: a stop held (code 3), friction stuck (2), a stop free (0),
# friction sliding (1), the last one held or stuck (its top bit the branch's last); with P, first a mass p on a piecewise damper (its guard, bit 0, set: the
# rebound c = 0.9), which puts every item's pair one bit on (the pair at bits 63-64 straddles
# two words). N = 15 with p, 32, 100, and 100 with p: 31, 64, 200 and 201 bits. The modes are
# those of p and the free copies alone (closed forms w = sqrt(k/m), lambda = -c/2m +- i
# sqrt(w^2 - (c/2m)^2)), each shape its own coordinate's unit vector (the held copies' zero);
# "branch" is the hex the branch was given
$PY - "$J" <<'PY' && ok || bad "modes --branch of wide held branches against the free copies' closed forms"
import json, math, subprocess, sys
J = sys.argv[1]
for N, P in ((15, 1), (32, 0), (100, 0), (100, 1)):
    ini = ["[model]", "type = network"]
    mass, k, c, free, bits, at = {}, {}, {}, [], 0, 0
    if P:
        ini += ["[mass.p]", "mass = 1.3", "[element.p]", "between = p ground", "k1 = 60",
                "damper = piecewise-linear", "c1_compression = 0.4", "c1_rebound = 0.9"]
        mass["p"], k["p"], c["p"], free, bits, at = 1.3, 60.0, 0.9, ["p"], 1, 1
    for i in range(N):
        x = "x%d" % i
        mass[x], k[x], c[x] = 1 + 0.01 * i, 100.0 + 3 * i, 0.2 + 0.003 * i
        ini += ["[mass.%s]" % x, "mass = %r" % mass[x], "[element.e%d]" % i,
                "between = %s ground" % x, "k1 = %r" % k[x], "damper = linear", "c = %r" % c[x]]
        ini += (["gap_compression = 0.01", "restitution = 0.5"] if i % 2 == 0 else
                ["friction = 1", "friction_static = 1.5"])
        code = (3, 2, 0, 1)[i % 4] if i < N - 1 else 3 - i % 2  # the last one held or stuck
        bits |= code << (at + 2 * i)
        if code < 2:
            free.append(x)
    with open("copies.ini", "w") as f:
        f.write("\n".join(ini) + "\n")
    free.sort(key=lambda x: k[x] / mass[x])
    for damped in ([], ["--damped"]):
        d = json.loads(subprocess.run([J, "modes", "--model", "copies.ini", "--branch", hex(bits),
                                       "--json"] + damped, capture_output=True, text=True,
                                      check=True).stdout)
        assert d["branch"] == hex(bits) and bits.bit_length() == at + 2 * N, d["branch"]
        assert len(d["modes"]) == len(free), (N, len(d["modes"]), len(free))
        for md, x in zip(d["modes"], free):
            w, z = math.sqrt(k[x] / mass[x]), c[x] / (2 * mass[x])
            assert abs(md["omega"] - w) < 1e-9 * w, (N, x, md["omega"], w)
            if damped:
                assert abs(md["lambda_re"] + z) < 1e-9 * w, (N, x, md["lambda_re"], -z)
                assert abs(md["lambda_im"] - math.sqrt(w * w - z * z)) < 1e-9 * w, (N, x, md)
            for y in mass:
                mag = math.hypot(md["shape"][y], md.get("shape_im", {}).get(y, 0.0))
                assert abs(mag - (y == x)) < 1e-9, (N, x, y, mag)
PY
# nnm, settle, rom and skeleton say why they do not apply at 201 bits (101 coordinates) as at 2,
# not that the model is too large
expect 2 "NNM does not apply to a model with a rigid stop \(element e0\): an impact" -- "$J" nnm --model copies.ini --nnm 1
expect 2 "NNM settling does not apply to a model with a rigid stop \(element e0\)" -- "$J" settle --model copies.ini --nnm 1 --amp 0.01
expect 2 "NNM does not apply to a model with a rigid stop \(element e0\)" -- "$J" rom --model copies.ini --nnm 1 --amp 0.01 --t-end 1
expect 2 "the skeleton does not apply to a model with a rigid stop \(element e0\)" -- "$J" skeleton --model copies.ini --nnm 1 --amp-max 0.1
expect 2 "--branch 0x10+: not a branch of this model \(a decimal mask or 0x and hex digits of 201 bits" -- "$J" modes --model copies.ini --branch 0x1$(printf '0%.0s' $(seq 51))

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]

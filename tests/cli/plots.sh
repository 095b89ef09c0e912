#!/usr/bin/env bash
# Figures and the one gnuplot runner (issue 11 items 2, 3 and the low items on gnuplot and
# skeleton; issue 12 item 5): user text never runs as gnuplot commands (the issue's --title,
# quotes, backquotes, newlines in titles, model file names and paths); a gnuplot that hangs is
# stopped, one that writes nothing or fails leaves no figure; every axis of every figure names
# its unit; text is set literally; a skeleton method that returns no point is reported, not a
# crash. What is checked comes from outside jounce: files that must not exist, the scripts'
# text, the exit status, and for the Floquet multipliers the fact that a conservative orbit
# at vanishing amplitude is the linear mode's, whose multipliers all lie on the unit circle.
# Usage: plots.sh PATH/TO/jounce
set -u
J=$(realpath "$1")
. "$(dirname "$0")/expect.sh" # network; ok, no and expect are this script's own, below
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir" || exit 1
pass=0 fail=0
ok() { if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $*"; fi; }
no() { if "$@"; then fail=$((fail + 1)); echo "FAIL (should not hold): $*"; else pass=$((pass + 1)); fi; }
# expect STATUS PATTERN command...: the status, one error line matching PATTERN
expect() {
  local want=$1 pattern=$2; shift 2
  local err rc
  err=$("$@" 2>&1 >/dev/null); rc=$?
  if [ "$rc" -eq "$want" ] && printf '%s' "$err" | grep -qE -- "$pattern" &&
     [ "$(printf '%s\n' "$err" | grep -c '^jounce: error')" -eq 1 ]; then pass=$((pass + 1))
  else fail=$((fail + 1)); echo "FAIL: $* -> $rc: $err (want $want, /$pattern/)"; fi
}
sim=("$J" simulate --model quarter-car-pwl --ic x1=0.05 --t-end 0.5)

# ---- item 3: user text reaches gnuplot only as literal text --------------------------------
# the issue's exact title: must not create P
ok "$J" compare --model full-car --ic z=0.1 --t-end 0.5 --plot c.png --title $'x"\nsystem "touch P"\n#' > /dev/null
no test -e P
ok test -s c.png
ok grep -qF "title 'x\"\\nsystem \"touch P\"\\n#'" c.gp
# the same with single quotes, a backquote and a macro
ok "$J" compare --model full-car --ic z=0.1 --t-end 0.5 --plot c2.png --title $'x\'\nsystem \'touch Q\'\n#`touch BQ` @x' > /dev/null
no test -e Q
no test -e BQ
ok grep -qF "'x''\\nsystem ''touch Q''\\n#\`touch BQ\` @x'" c2.gp
# a model file whose name has a quote, a newline and gnuplot's comment sign (title text)
"$J" show --model quarter-car-pwl > base.ini
mfile=$'m\'\nsystem \'touch R\'\n#.ini'
cp base.ini "$mfile"
ok "$J" simulate --model "$mfile" --ic x1=0.05 --t-end 0.5 --plot m.png > /dev/null
no test -e R
ok test -s m.png
# a mass name with an underscore: set literally (noenhanced), never a subscript
network net.ini "front_body=100" \
  "to_ground: between = front_body ground; k1 = 10000; damper = piecewise-linear; c1_compression = 100; c1_rebound = 300"
ok "$J" simulate --model net.ini --ic front_body=0.01 --t-end 0.5 --plot n.png > /dev/null
ok grep -q "noenhanced" n.gp
ok grep -qF "title 'front_body'" n.gp
# paths: a newline in --plot or in a data file named in the script is refused before the run
expect 2 "--plot: the path has a control character" "${sim[@]}" --plot $'p\nsystem "touch S"\n.png'
no test -e S
ok test -z "$(ls | grep -F 'touch S')" # no figure under that name either
expect 2 "--out: the path has a control character" "${sim[@]}" --out $'o\n.csv' --plot o.png
expect 2 "--plot: the path has a control character" "$J" skeleton --model quarter-car-pwc --nnm 1 --amp-max 0.01 --points 5 --plot $'k\tx.png'
expect 2 "--surface: the path has a control character" "$J" nnm --model quarter-car-pwc --nnm 1 --surface $'s\n.csv' --plot s.png
expect 2 "--plot: the path has a control character" "$J" sweep --job simulate --model quarter-car-pwl --t-end 0.1 --sweep ic.x1=0.01:0.02:2 --out w.csv --plot $'w\n.png'
# a quote in the image's and the data's path is fine: gnuplot is given it literally
mkdir "q'dir"
ok "${sim[@]}" --out "q'dir/t'1.csv" --plot "it's.png" > /dev/null
ok test -s "it's.png"
ok test -s "it's.gp"

# ---- the gnuplot runner: time-out, empty output, failure, absence -------------------------
mkdir fake
real_path=$PATH
cat > fake/gnuplot <<'EOF'
#!/bin/sh
# stands in for a gnuplot that hangs: it never reads the script and never exits
echo $$ > "$FAKE_PID"
exec sleep 1000
EOF
chmod +x fake/gnuplot
export FAKE_PID="$dir/fake.pid"
expect 1 "gnuplot did not finish within 1 s and was stopped" env PATH="$dir/fake:$real_path" JOUNCE_PLOT_TIMEOUT=1 "${sim[@]}" --plot hang.png
no test -e hang.png
no test -e hang.gp
ok test -z "$(ls | grep '\.tmp\.')"
no kill -0 "$(cat "$FAKE_PID")" 2> /dev/null # the hanging process was killed
# the same for a figure of the mode commands (the same runner)
expect 1 "gnuplot did not finish within 1 s" env PATH="$dir/fake:$real_path" JOUNCE_PLOT_TIMEOUT=1 "$J" modes --model full-car --plot mh.png
no test -e mh.png
cat > fake/gnuplot <<'EOF'
#!/bin/sh
# a gnuplot that reads the script, writes nothing and says it succeeded
cat > /dev/null
exit 0
EOF
expect 1 "gnuplot exited without writing empty.png; no figure written" env PATH="$dir/fake:$real_path" "${sim[@]}" --plot empty.png
no test -e empty.png
no test -e empty.gp
expect 1 "gnuplot exited without writing" env PATH="$dir/fake:$real_path" "$J" skeleton --model quarter-car-pwc --nnm 1 --amp-max 0.01 --points 5 --plot se.png
no test -e se.png
cat > fake/gnuplot <<'EOF'
#!/bin/sh
cat > /dev/null
echo "line 3: something went wrong" >&2
exit 1
EOF
expect 1 "gnuplot failed: line 3: something went wrong" env PATH="$dir/fake:$real_path" "${sim[@]}" --plot failed.png
no test -e failed.png
rm fake/gnuplot
mkdir nobin
ln -s "$(command -v sh)" nobin/sh
expect 1 "gnuplot could not be run" env PATH="$dir/nobin" "${sim[@]}" --plot none.png
no test -e none.png
expect 2 "JOUNCE_PLOT_TIMEOUT: not a number of seconds" env JOUNCE_PLOT_TIMEOUT=soon "${sim[@]}" --plot t.png
expect 2 "--plot x.jpg: unknown image format" "${sim[@]}" --plot x.jpg

# ---- one figure style: every axis names its quantity and unit ----------------------------
ok "$J" simulate --model full-car-pwl --ic z=50mm --ic beta=3deg --t-end 1 --plot car.png > /dev/null
ok grep -qF "set ylabel 'position [m]'" car.gp
ok grep -qF "set ylabel 'angle [deg]'" car.gp
ok grep -q "with steps" car.gp        # the branch as a step
ok grep -qF "set format y '%.0f'" car.gp # with integer ticks
no grep -q "mrad\|mm or" car.gp
ok "$J" skeleton --model full-car --nnm 3 --amp-max 3deg --points 5 --method harmonic --plot sk.png > /dev/null
ok grep -qF "set xlabel 'amplitude of beta [deg]'" sk.gp
ok grep -qF "set ylabel 'frequency [Hz]'" sk.gp
ok "$J" settle --model quarter-car-pwl --nnm 1 --amp 0.05 --t-end 1 --plot st.png > /dev/null
ok grep -qF "set ylabel 'x2 [m]'" st.gp
ok grep -qF "set ylabel 'x2_dot [m/s]'" st.gp
ok "$J" sweep --job settle --model quarter-car-pwc --nnm 1 --order 7 --t-end 1 --quiet \
  --sweep amp=0.01:0.025:2 --sweep set.damper.c1_rebound=2000:4000:2 --out map.csv --plot map.png
ok grep -qF "set xlabel 'start amplitude of x1 [m]'" map.gp
ok grep -qF "set ylabel 'damper.c1_rebound [N s/m]'" map.gp
ok grep -qF "set cblabel 'mean tau [s]'" map.gp
ok grep -qF "strcol(" map.gp # the unreliable cells are marked
ok grep -qF "series not reliable" map.gp
# every ylabel/xlabel of every script written here carries a unit in brackets
for gp in *.gp; do
  while IFS= read -r line; do
    case "$line" in *"''"*) continue ;; esac # an empty label (a shared axis)
    printf '%s' "$line" | grep -q '\[.*\]' || { fail=$((fail + 1)); echo "FAIL: $gp: no unit: $line"; }
  done < <(grep -E "^set [xyz]label '|^set cblabel '" "$gp")
done

# ---- item 2: a skeleton method with no point ---------------------------------------------
# the issue's network: the stiff spring k3 = 1e30 leaves every method without a first point
network F.ini "a=1 b=1" \
  "ga: between = a ground; k1 = 1000; k3 = 1e-12" \
  "gb: between = b ground; k1 = 1000; k3 = 1e30" \
  "ab: between = a b; k1 = 2; damper = piecewise-linear; c1_compression = 1; c1_rebound = 2"
"$J" skeleton --model F.ini --nnm 1 --amp-max 0.05 --points 10 > sk0.txt 2> sk0.err; rc=$?
ok test "$rc" -eq 0
ok grep -q "^shooting  *0 .* shooting: no periodic orbit" sk0.txt
ok grep -q "harmonic against shooting: nothing compared" sk0.txt
for m in harmonic shooting nnm; do
  "$J" skeleton --model F.ini --nnm 1 --amp-max 0.05 --points 10 --method $m --out "sk-$m.csv" > /dev/null; rc=$?
  ok test "$rc" -eq 0
  ok test "$(wc -l < "sk-$m.csv")" -eq 1 # the header alone
done
expect 2 "--plot sk0.png: no method computed a point" "$J" skeleton --model F.ini --nnm 1 --amp-max 0.05 --points 10 --plot sk0.png
no test -e sk0.png
no test -e sk0.csv
# low: an amplitude so small that shooting has one point: nothing is compared, and says so
"$J" skeleton --model full-car --nnm 1 --amp-max 1e-300 --points 10 > tiny.txt
ok grep -q "harmonic against shooting: nothing compared" tiny.txt
no grep -q "difference 0.000e+00" tiny.txt
# low: a conservative orbit at small amplitude is the linear mode's, whose multipliers lie on
# the unit circle; none may be reported off it
for nnm in 1 3 7; do
  "$J" skeleton --model full-car --nnm $nnm --amp-max 1e-6 --points 5 --method shooting > fl.txt
  ok grep -q "^shooting: 0 of [0-9]* orbits with a Floquet multiplier off" fl.txt
done
"$J" skeleton --model quarter-car-pwc --nnm 2 --amp-max 1e-7 --points 5 --method shooting > fl.txt
ok grep -q "^shooting: 0 of [0-9]* orbits" fl.txt

# ---- item 15: rom compares switch sequences and refuses grids that alias ------------------
# the issue's run: a 500 s grid over 1e6 s said 7.5e-22; the limit is a 20th of the shortest
# period of the full model (wheel hop, 0.108 s)
expect 2 "--t-end 1e\+06: the default comparison grid, T/2000 = 500 s, would alias the motion .*shortest period is 0.1079 s.*--dt-out 0.005394" "$J" rom --model quarter-car-pwl --nnm 1 --amp 0.05 --t-end 1e6
expect 2 "--dt-out 0.1: the comparison grid would alias the motion" "$J" rom --model quarter-car-pwl --nnm 1 --amp 0.05 --t-end 3 --dt-out 0.1
ok "$J" rom --model quarter-car-pwl --nnm 1 --amp 0.05 --t-end 3 --dt-out 0.005 > /dev/null
# the switch counts it prints against the sign changes of V = x1' - x2' in its own CSV
# columns (the grid is fine enough here: switches are tens of ms apart)
"$J" rom --model quarter-car-pwl --nnm 1 --amp 0.05 --t-end 3 --out rom.csv > rom.txt
cat > count.py <<'PY'
import csv, sys
r = list(csv.DictReader(open(sys.argv[1])))
def changes(suffix):
    s = [float(x['x1_dot' + suffix]) - float(x['x2_dot' + suffix]) for x in r]
    return sum(1 for a, b in zip(s, s[1:]) if (a < 0) != (b < 0))
print(changes('_rom'), changes(''), r[0]['rom_mode'], r[0]['mode'])
PY
read -r n_rom n_full b_rom b_full <<< "$(/usr/bin/python3 count.py rom.csv)"
ok grep -q "^switches: reduced $n_rom, full $n_full; the first [0-9]* agree in order" rom.txt
# the start rule: the full model, started from the reduced model's point, starts in the
# reduced model's branch
ok test "$b_rom" = "$b_full"
ok grep -q "from rest on the manifold of branch $b_rom," rom.txt
# the start rule (Also): where no branch's manifold point starts in that branch, rom says so
expect 2 "--amp 0.05: no branch is self-consistent for NNM 1 at x1 = 0.05, x1_dot = 0 \(branch 0's point enters 1; branch 1's point enters 0\)" "$J" rom --model quarter-car-pwc --nnm 1 --amp 0.05 --t-end 3

# ---- Also: jounce show prints the gravity a unilateral tyre uses, and it loads back ---------
"$J" show --model full-car-pwl --set tyre.contact=unilateral > uni.ini
ok grep -qx "gravity = 9.81" uni.ini
"$J" show --model uni.ini > uni2.ini
ok test "$(tail -n +2 uni.ini)" = "$(tail -n +2 uni2.ini)"
no grep -q "gravity" <("$J" show --model full-car-pwl) # a bilateral tyre uses none

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]

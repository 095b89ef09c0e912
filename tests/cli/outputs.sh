#!/usr/bin/env bash
# Outputs as a class (issue 11, items 1, 5, 6, 7, 9 and the low items on signals and one-line
# errors), across the commands: paths that are not plain files (links, /dev/stdout, '-', FIFOs,
# devices), outputs that are the same file as another output or as the input, results of
# several files committed together, every write checked (stdout too), bounds on the rows of a
# run, every fatal signal cleaning up, and user text escaped in the one-line error. What a
# command wrote is checked against what the shell sees (the file type, the bytes, the rows the
# grid must have), never against numbers taken from an earlier run.
# Usage: outputs.sh PATH/TO/jounce
set -u
J=$(realpath "$1")
here=$(dirname "$(realpath "$0")")
dir=$(mktemp -d)
cleanup() {
  mountpoint -q "$dir/tiny" 2>/dev/null && umount "$dir/tiny"
  rm -rf "$dir"
}
trap cleanup EXIT
cd "$dir"
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
no_temps() { ! ls -a . "$@" 2>/dev/null | grep -q '\.tmp\.'; }
sim=("$J" simulate --model quarter-car-pwl --ic x1=0.05 --t-end 0.5)

. "$here/expect.sh" # expect STATUS PATTERN -- command...: one error line

# ---- 1. output paths that are not plain files ------------------------------------------------
"${sim[@]}" --out ref.csv > /dev/null 2>&1 || bad "reference run"
rows=$(wc -l < ref.csv)
# the issue's command: /dev/stdout stays the system's link, the rows reach the redirection
"${sim[@]}" --out /dev/stdout > f.txt 2> e; rc=$?
if [ ! -L /dev/stdout ] && [ "$(id -u)" -eq 0 ]; then # the defect itself: put the link back
  rm -f /dev/stdout && ln -s /proc/self/fd/1 /dev/stdout
  bad "/dev/stdout was replaced by a file (restored)"
fi
[ $rc -eq 0 ] && [ -L /dev/stdout ] && cmp -s f.txt ref.csv && ok ||
  bad "--out /dev/stdout > f.txt: exit $rc, link $(ls -l /dev/stdout), $(head -c 80 f.txt)"
grep -q "switches" e && ok || bad "--out /dev/stdout: the summary should go to stderr: $(cat e)"
# '-' is stdout, and no file named '-' appears
"${sim[@]}" --out - > g.txt 2> /dev/null && [ ! -e ./- ] && cmp -s g.txt ref.csv && ok ||
  bad "--out -: $(ls)"
# a link to a regular file: the target is replaced, the link stays a link to it
echo old > target.csv && ln -s target.csv link.csv
"${sim[@]}" --out link.csv > /dev/null 2>&1
[ -L link.csv ] && [ "$(readlink link.csv)" = target.csv ] && cmp -s target.csv ref.csv && no_temps && ok ||
  bad "symlinked --out: $(ls -l)"
# a link into another folder, and a dangling link: the temporary lives beside the target
mkdir -p sub && ln -s sub/new.csv dangling.csv && ln -s "$dir/sub/abs.csv" abs.csv
"${sim[@]}" --out dangling.csv --events abs.csv > /dev/null 2>&1
[ -L dangling.csv ] && cmp -s sub/new.csv ref.csv && [ -L abs.csv ] && [ -f sub/abs.csv ] &&
  no_temps sub && ok || bad "dangling / absolute links: $(ls -l . sub)"
# the same through every command that writes a file: links stay links
ln -s tr.csv rl.csv && ln -s sk.csv sl.csv && ln -s st.csv tl.csv && ln -s nj.json nl.json
ln -s cm.csv cl.csv
"$J" rom --model quarter-car-pwl --nnm 1 --amp 0.02 --t-end 0.2 --order 3 --out rl.csv > /dev/null 2>&1
"$J" skeleton --model quarter-car-pwc --nnm 1 --amp-max 0.02 --method harmonic --points 5 --out sl.csv > /dev/null 2>&1
"$J" settle --model quarter-car-pwl --nnm 1 --amp 0.05 --order 3 --t-end 0.5 --out tl.csv > /dev/null 2>&1
"$J" nnm --model quarter-car-pwc --nnm 1 --order 3 --json nl.json > /dev/null 2>&1
"$J" compare --model quarter-car-pwc --ic x1=0.05 --t-end 0.2 --out cl.csv > /dev/null 2>&1
for l in rl.csv sl.csv tl.csv nl.json cl.csv; do
  [ -L "$l" ] && [ -s "$(readlink "$l")" ] && ok || bad "link $l: $(ls -l "$l" "$(readlink "$l")" 2>&1)"
done
# a FIFO is written in place, and stays a FIFO
mkfifo pipe && { cat pipe > from-pipe & }
"${sim[@]}" --out pipe > /dev/null 2>&1; rc=$?
wait
[ $rc -eq 0 ] && [ -p pipe ] && cmp -s from-pipe ref.csv && ok || bad "FIFO: exit $rc, $(ls -l pipe)"
# stdout through every command that writes a file, with the text summary moved to stderr
for c in "rom --model quarter-car-pwl --nnm 1 --amp 0.02 --t-end 0.2 --order 3" \
  "skeleton --model quarter-car-pwc --nnm 1 --amp-max 0.02 --method harmonic --points 5" \
  "settle --model quarter-car-pwl --nnm 1 --amp 0.05 --order 3 --t-end 0.5" \
  "compare --model quarter-car-pwc --ic x1=0.05 --t-end 0.2"; do
  # shellcheck disable=SC2086
  "$J" $c --out - > so.csv 2> /dev/null; rc=$?
  # every line a CSV row of the header's width: nothing of the summary mixed in
  w=$(head -1 so.csv | awk -F, '{print NF}')
  [ $rc -eq 0 ] && [ ! -e ./- ] && [ "$(wc -l < so.csv)" -gt 2 ] &&
    awk -F, -v w="$w" 'NF != w && NF > 0 {bad = 1} END {exit bad}' so.csv && ok ||
    bad "$c --out -: exit $rc, $(head -c 200 so.csv)"
done
"$J" nnm --model quarter-car-pwc --nnm 1 --order 3 --json /dev/stdout > nj.txt 2> /dev/null &&
  /usr/bin/python3 -c 'import json,sys; json.load(open(sys.argv[1]))' nj.txt && ok ||
  bad "nnm --json /dev/stdout: $(head -c 200 nj.txt)"
# a sweep into a device keeps no journal beside it; into stdout neither
sw=("$J" sweep --job simulate --model quarter-car-pwl --sweep ic.x1=0.01:0.02:2 --t-end 0.1 --quiet)
"${sw[@]}" --out /dev/full > /dev/null 2> e; rc=$?
[ $rc -eq 1 ] && [ ! -e /dev/full.journal ] && ok || bad "sweep --out /dev/full: exit $rc, $(ls /dev/full*)"
"${sw[@]}" --out - > sw.txt 2> /dev/null; rc=$?
[ $rc -eq 0 ] && [ "$(wc -l < sw.txt)" -eq 3 ] && ! ls | grep -q journal && ok ||
  bad "sweep --out -: exit $rc, $(cat sw.txt), $(ls)"
# a directory or a socket is no output
mkdir -p adir
expect 2 "--out adir: is a directory" -- "${sim[@]}" --out adir
expect 2 "--json adir: is a directory" -- "$J" nnm --model quarter-car-pwc --nnm 1 --order 3 --json adir
/usr/bin/python3 -c 'import socket,sys; socket.socket(socket.AF_UNIX).bind(sys.argv[1])' sock
expect 2 "--events sock: is a socket" -- "${sim[@]}" --events sock
# as another user, /dev/stdout redirected into a folder that user cannot write is written in
# place (it used to fail with "cannot create a file here")
if [ "$(id -u)" -eq 0 ] && id nobody > /dev/null 2>&1; then
  mkdir -p locked && chmod 755 locked
  # nobody runs a copy in a folder it can reach: the build tree may sit under a folder only its
  # owner can enter (a clone into mktemp -d), which is not what this case is about
  bin=$(mktemp -d) && chmod 755 "$bin" && cp "$J" "$bin/jounce"
  runuser -u nobody -- "$bin/jounce" "${sim[@]:1}" --out /dev/stdout > locked/f.txt 2> e; rc=$?
  rm -rf "$bin"
  [ $rc -eq 0 ] && cmp -s locked/f.txt ref.csv && ok || bad "as nobody: exit $rc, $(cat e)"
else
  echo "note: not root: the run as another user is not exercised"
fi

# ---- 5. colliding outputs, and an output that is the input -----------------------------------
"$J" show --model quarter-car-pwl > m.ini
echo keep > same.csv
cp m.ini m.before
expect 2 "--out same.csv and --events same.csv are the same file" -- "${sim[@]}" --out same.csv --events same.csv
expect 2 "--model m.ini and --out m.ini are the same file; an output would replace an input" -- \
  "$J" simulate --model m.ini --ic x1=0.05 --t-end 0.1 --out m.ini
expect 2 "--out s.gp and --plot's script s.gp are the same file" -- "${sim[@]}" --out s.gp --plot s.png
expect 2 "--out p.svg and --plot p.svg are the same file" -- "${sim[@]}" --out p.svg --plot p.svg
[ "$(cat same.csv)" = keep ] && cmp -s m.ini m.before && [ ! -e s.gp ] && [ ! -e p.svg ] && ok ||
  bad "a refused collision wrote something: $(ls)"
# other members: spelled differently, through a link, a hard link, derived names, stdout twice
ln m.ini hard.ini
ln -s same.csv same-link.csv
expect 2 "--out ./same.csv and --events same.csv" -- "${sim[@]}" --out ./same.csv --events same.csv
expect 2 "--out same-link.csv and --events same.csv" -- "${sim[@]}" --out same-link.csv --events same.csv
expect 2 "--model hard.ini and --events m.ini" -- "$J" simulate --model hard.ini --t-end 0.1 --events m.ini
expect 2 "--out sub/../n.csv and --events n.csv" -- "${sim[@]}" --out sub/../n.csv --events n.csv
expect 2 "--out - and --events - are the same file" -- "${sim[@]}" --out - --events -
expect 2 "--json - and --out - are the same file" -- "${sim[@]}" --out - --json
expect 2 "--json x.csv and --surface x.csv" -- "$J" nnm --model quarter-car-pwc --nnm 1 --json x.csv --surface x.csv
expect 2 "--json x.traj.csv and --surface's trajectory x.traj.csv" -- \
  "$J" nnm --model quarter-car-pwc --nnm 1 --json x.traj.csv --surface x.csv
expect 2 "--out k.gp and --plot's script k.gp" -- \
  "$J" skeleton --model quarter-car-pwc --nnm 1 --amp-max 0.02 --out k.gp --plot k.png
expect 2 "--model m.ini and --out m.ini" -- "$J" settle --model m.ini --nnm 1 --amp 0.05 --out m.ini
expect 2 "--model m.ini and --out m.ini" -- "$J" rom --model m.ini --nnm 1 --amp 0.02 --t-end 1 --out m.ini
expect 2 "--model m.ini and --out m.ini" -- "$J" compare --model m.ini --ic x1=0.05 --t-end 1 --out m.ini
expect 2 "--model m.ini and --out m.ini" -- "${sw[@]/quarter-car-pwl/m.ini}" --out m.ini
expect 2 "--out q.gp and --plot's script q.gp" -- "${sw[@]}" --out q.gp --plot q.png
cp m.ini mm.gp
expect 2 "--model mm.gp and --plot's script mm.gp" -- "$J" modes --model mm.gp --plot mm.svg
[ "$(cat same.csv)" = keep ] && cmp -s m.ini m.before && no_temps && ok || bad "collisions wrote: $(ls)"
# what is not a collision: several outputs to /dev/null, and compare's figure data shared
# with --out (written once)
"${sim[@]}" --out /dev/null --events /dev/null > /dev/null 2>&1 && ok || bad "two outputs to /dev/null refused"

# ---- 6. the files of one result are committed together ---------------------------------------
echo previous > o.csv && echo previous > e.csv
# the issue's case: the events file's disk is full; the trajectory must stay as it was
if [ "$(id -u)" -eq 0 ] && mkdir -p tiny && mount -t tmpfs -o size=8k tmpfs tiny 2>/dev/null; then
  head -c 8192 /dev/zero > tiny/fill 2>/dev/null
  "${sim[@]}" --out o.csv --events tiny/e.csv > /dev/null 2> e; rc=$?
  [ $rc -eq 1 ] && [ "$(cat o.csv)" = previous ] && [ ! -e tiny/e.csv ] && no_temps tiny && ok ||
    bad "full tiny/: exit $rc, o.csv: $(head -c 40 o.csv), $(cat e)"
  umount tiny
else
  echo "note: not root or no tmpfs: the full-disk commit case is not exercised"
fi
# a figure that fails after its data was written: the data files are put back as they were
mkdir -p nognu && ln -sf /bin/false nognu/gnuplot
PATH="$dir/nognu:$PATH" "${sim[@]}" --out o.csv --events e.csv --plot o.svg > /dev/null 2> e; rc=$?
[ $rc -eq 1 ] && [ "$(cat o.csv)" = previous ] && [ "$(cat e.csv)" = previous ] && [ ! -e o.svg ] &&
  [ ! -e o.gp ] && no_temps && ok || bad "simulate, failed figure: exit $rc, $(ls), $(cat e)"
echo previous > surf.csv
PATH="$dir/nognu:$PATH" "$J" nnm --model quarter-car-pwc --nnm 1 --order 3 --surface surf.csv --plot surf.png > /dev/null 2>&1; rc=$?
[ $rc -eq 1 ] && [ "$(cat surf.csv)" = previous ] && [ ! -e surf.traj.csv ] && no_temps && ok ||
  bad "nnm --surface, failed figure: exit $rc, $(ls surf*)"
echo previous > set.csv
PATH="$dir/nognu:$PATH" "$J" settle --model quarter-car-pwl --nnm 1 --amp 0.05 --order 3 --t-end 0.5 --out set.csv --plot set.png > /dev/null 2>&1; rc=$?
[ $rc -eq 1 ] && [ "$(cat set.csv)" = previous ] && [ ! -e set.png ] && no_temps && ok ||
  bad "settle, failed figure: exit $rc, $(ls set*)"
# a sweep whose figure fails keeps its journal (a rerun resumes) and no results file
PATH="$dir/nognu:$PATH" "${sw[@]}" --out map.csv --plot map.png > /dev/null 2>&1; rc=$?
[ $rc -eq 1 ] && [ ! -e map.csv ] && [ -s map.csv.journal ] && no_temps && ok ||
  bad "sweep, failed figure: exit $rc, $(ls map*)"

# ---- 7. every write is checked, stdout included ----------------------------------------------
for c in "show --model quarter-car-pwl" "models" "models --laws" "modes --model quarter-car-pwl --json" \
  "settle --model quarter-car-pwl --nnm 1 --amp 0.05 --order 3 --t-end 0.5 --json" \
  "skeleton --model quarter-car-pwc --nnm 1 --amp-max 0.02 --method harmonic --points 5" \
  "rom --model quarter-car-pwl --nnm 1 --amp 0.02 --t-end 0.2 --order 3" \
  "simulate --model quarter-car-pwl --ic x1=0.05 --t-end 0.2" "simulate --help" "version"; do
  # shellcheck disable=SC2086
  expect 1 "^jounce: error: stdout: write failed(: No space left on device)?$" -- sh -c "\"\$0\" $c > /dev/full" "$J"
  # shellcheck disable=SC2086
  expect 1 "^jounce: error: stdout: write failed" -- sh -c "\"\$0\" $c >&-" "$J"
done
# nnm --json - puts its tables on stderr: the error is the last line there
for redirect in "> /dev/full" ">&-"; do
  sh -c "\"\$0\" nnm --model quarter-car-pwc --nnm 1 --order 3 --json - $redirect" "$J" 2> e; rc=$?
  [ $rc -eq 1 ] && tail -1 e | grep -q "^jounce: error: stdout: write failed" && ok || bad "nnm --json - $redirect: exit $rc"
done
# with stdout closed, a file written by the run is never mistaken for stdout, and the failed
# run leaves no file
"${sim[@]}" --out closed.csv >&- 2> /dev/null; rc=$?
[ $rc -eq 1 ] && [ ! -e closed.csv ] && no_temps && ok || bad "closed stdout with --out: exit $rc, $(ls)"

# ---- 9. bounds on the rows of a run ----------------------------------------------------------
expect 2 "10000000001 output rows, more than the 10000000 allowed; raise --max-rows" -- \
  "$J" simulate --model quarter-car-pwl --ic x1=0.05 --t-end 10 --dt-out 1e-9 --out big.csv
[ ! -e big.csv ] && ok || bad "a refused run wrote big.csv"
expect 2 "--t-end 1e\+12 with --dt-out 1 is 1000000000001 output rows" -- \
  "$J" settle --model quarter-car-pwl --nnm 1 --amp 0.05 --t-end 1e12 --dt-out 1
expect 2 "--t-end 1e\+09 with --dt-out 0.001 is 1000000000001 output rows" -- \
  "$J" compare --model quarter-car-pwc --ic x1=0.05 --t-end 1e9 --dt-out 1e-3
expect 2 "is 100000000001 output rows" -- "$J" rom --model quarter-car-pwl --nnm 1 --amp 0.02 --t-end 1e8 --dt-out 1e-3
expect 2 "is 1000000001 output rows" -- "${sw[@]}" --t-end 1e6 --out map2.csv
# the bound is the grid's length, t_end / dt + 1, and --max-rows moves it
expect 2 "--t-end 1 with --dt-out 0.001 is 1001 output rows, more than the 1000 allowed" -- \
  "$J" simulate --model quarter-car-pwl --ic x1=0.05 --t-end 1 --max-rows 1000
"$J" simulate --model quarter-car-pwl --ic x1=0.05 --t-end 1 --max-rows 1001 --out b.csv --events be.csv > /dev/null 2>&1; rc=$?
# rows: the header, 1001 grid rows and one row per switch event time
sw_t=$(tail -n +2 be.csv | cut -d, -f1 | sort -u | wc -l)
[ $rc -eq 0 ] && [ "$(wc -l < b.csv)" -eq $((1 + 1001 + sw_t)) ] && ok || bad "--max-rows 1001: exit $rc, $(wc -l < b.csv) lines"
expect 2 "--max-rows 1.5: not a whole number" -- "$J" simulate --model quarter-car-pwl --t-end 1 --max-rows 1.5

# ---- low: every fatal signal leaves no temporary and the previous file ------------------------
long=("$J" simulate --model full-car-pwl --ic z=100mm --t-end 100000 --dt-out 1e-4 --max-rows 2e9)
for sig in HUP QUIT PIPE ALRM USR1 USR2 VTALRM XCPU; do
  echo previous > sig.csv
  "${long[@]}" --out sig.csv --events sig-ev.csv > /dev/null 2>&1 & pid=$!
  for _ in $(seq 1 100); do ls | grep -q 'sig.csv.tmp' && break; sleep 0.05; done
  sleep 0.2
  kill -"$sig" $pid; wait $pid; rc=$?
  want=$((128 + $(kill -l "$sig")))
  [ $rc -eq $want ] && [ "$(cat sig.csv)" = previous ] && [ ! -e sig-ev.csv ] && no_temps && ok ||
    bad "SIG$sig: exit $rc (want $want), $(ls)"
done
# SIGXFSZ, from a file over `ulimit -f`, becomes a write error: one line, exit 1, nothing left
(ulimit -f 64; "$J" simulate --model quarter-car-pwl --ic x1=0.05 --t-end 10 --out fat.csv > /dev/null 2> e); rc=$?
[ $rc -eq 1 ] && grep -qx "jounce: error: fat.csv: write failed: File too large" e && [ ! -e fat.csv ] && no_temps && ok ||
  bad "ulimit -f: exit $rc, $(cat e), $(ls)"
# a reader that goes away (SIGPIPE on stdout): killed by the signal, the other outputs cleaned
"${long[@]}" --out - --events pipe-ev.csv 2> /dev/null | head -1 > /dev/null
rc=${PIPESTATUS[0]}
[ $rc -eq 141 ] && [ ! -e pipe-ev.csv ] && no_temps && ok || bad "| head: exit $rc, $(ls)"

# ---- low: user text with newlines or control characters stays on one line ---------------------
expect 2 "a\\\\nb.ini: cannot open" -- "$J" simulate --model $'a\nb.ini' --t-end 1
expect 2 "--ic x\\\\n1=1: expected name=value|names no state" -- "${sim[@]}" --ic $'x\n1=1'
expect 2 "--integrator e\\\\x1b\[31m: unknown" -- "${sim[@]}" --integrator $'e\e[31m'
expect 1 "no\\\\nsuch/o.csv: cannot create a file here" -- "${sim[@]}" --out $'no\nsuch/o.csv'
expect 2 "--sweep k\\\\n=1: unknown key" -- "${sw[@]}" --sweep $'k\n=1' --out nl.csv
expect 2 "--t-end 1\\\\r: not a finite number" -- "$J" simulate --model quarter-car-pwl --t-end $'1\r'

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]

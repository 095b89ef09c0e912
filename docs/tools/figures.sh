#!/usr/bin/env bash
# Regenerates every figure of docs/ with the jounce commands the pages quote (the model files
# the guide writes are taken from the guide itself), into OUTDIR: each figure NAME.png with
# the gnuplot script jounce kept for it, NAME.gp (its data, NAME.csv, is left out of the
# repository: `jounce ... --plot` remakes it). The figure of docs/nnm-methods.md comes from
# docs/tools/nnm_methods.sh (about a minute); --no-nnm-methods leaves it out.
# Usage: docs/tools/figures.sh PATH/TO/jounce [OUTDIR] [--no-nnm-methods]
#        (OUTDIR default docs/figures; tests/docs_check.sh compares a fresh run with it)
set -eu
J=$(realpath "$1")
here=$(cd "$(dirname "$0")" && pwd)
out=$(realpath "${2:-$here/../figures}")
methods=1
[ "${3:-}" = "--no-nnm-methods" ] && methods=0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
# fig NAME COMMAND...: COMMAND draws $work/NAME.png; the image and its script go to OUTDIR
fig() {
  local name=$1
  shift
  "$@" > /dev/null
  cp "$work/$name.png" "$work/$name.gp" "$out/"
}
sed -n "/^cat > jounce-guide\/seat.ini <<'EOF'$/,/^EOF$/p" "$here/../guide.md" | sed '1d;$d' > seat.ini

# docs/guide.md
"$J" demo --out-dir demo > /dev/null
cp demo/demo.png "$out/guide-demo.png"
cp demo/demo.gp "$out/guide-demo.gp"
fig guide-quarter-car "$J" simulate --model quarter-car-pwc --ic x1=50mm --t-end 3 --plot "$work/guide-quarter-car.png"
fig guide-full-car "$J" simulate --model full-car-pwl --ic z=50mm --ic beta=3deg --t-end 3 --plot "$work/guide-full-car.png"
fig guide-seat "$J" simulate --model seat.ini --ic body=40mm --t-end 2 --plot "$work/guide-seat.png"
fig guide-modes "$J" modes --model full-car --plot "$work/guide-modes.png"
fig guide-nnm1 "$J" nnm --model full-car --nnm 1 --order 9 --surface "$work/guide-nnm1.csv" --amp 0.05 --plot "$work/guide-nnm1.png"
fig guide-skeleton "$J" skeleton --model full-car --nnm 1 --amp 0.1 --plot "$work/guide-skeleton.png"
fig guide-rom "$J" rom --model quarter-car-pwc --nnm 1 --amp 0.02 --t-end 3 --plot "$work/guide-rom.png"
fig guide-sweep-map "$J" sweep --job simulate --model quarter-car-pwc --t-end 2 --quiet \
  --sweep ic.x1=0.01:0.1:19 --sweep set.damper.c1_rebound=1000:5000:21 \
  --out "$work/guide-sweep-map.csv" --plot "$work/guide-sweep-map.png" --plot-vars final_state_norm
# the guide runs this one on two MPI ranks; the file is the same on threads (tests/cli/sweep.sh)
fig guide-settle-map "$J" sweep --job settle --model quarter-car-pwc --nnm 1 --order 7 --t-end 3.6 --quiet \
  --sweep amp=0.005:0.025:9 --sweep set.damper.c1_rebound=1500:6000:10 \
  --out "$work/guide-settle-map.csv" --plot "$work/guide-settle-map.png" --plot-vars mean_tau
# docs/guide.md and docs/validation.md: the paper's Figs. 6-8
fig heave "$J" compare --model full-car --ic z=100mm --t-end 5 --plot "$work/heave.png"
fig pitch "$J" compare --model full-car --ic alpha=3.5deg --t-end 5 --plot "$work/pitch.png"
fig roll "$J" compare --model full-car --ic beta=6deg --t-end 5 --plot "$work/roll.png"
# docs/settle.md (and the guide's settle figure)
fig settle_quarter_pwl "$J" settle --model quarter-car-pwl --nnm 1 --amp 0.05 --plot "$work/settle_quarter_pwl.png"
fig settle_quarter_pwc "$J" settle --model quarter-car-pwc --nnm 1 --amp 0.02 --order 7 --plot "$work/settle_quarter_pwc.png"
fig settle_full_pwl "$J" settle --model full-car-pwl --nnm 1 --amp 0.05 --plot "$work/settle_full_pwl.png"
# docs/road.md: the worked examples
fig road-bump30 "$J" simulate --model quarter-car-pwl --road half-sine:height=70mm,length=0.5,at=1 \
  --speed 30kmh --t-end 3 --outputs x1_ddot,load_tyre,r_tyre,kind --out "$work/bump30.csv" \
  --plot "$work/road-bump30.png"
fig road-pothole "$J" simulate --model full-car-pwl --set tyre.contact=unilateral --t-end 3 \
  --speed 10 --road pothole:depth=40mm,length=0.6,at=2,track=left --plot "$work/road-pothole.png"
fig road-iso-c "$J" ride --model full-car-pwl --set tyre.contact=unilateral --t-end 20 --speed 20 \
  --road iso8608:class=C,length=400,seed=1 --plot "$work/road-iso-c.png"
cp "$work/road-iso-c.psd.png" "$work/road-iso-c.psd.gp" "$out/"
# docs/semiactive.md (the ride table's runs, through build/tests/ride_figures)
"$here/semiactive.sh" "$J" "$out" > /dev/null
# docs/forced.md
# (the page writes the file twice: the first copy)
sed -n "/^cat > cubic-linear-damper.ini <<'EOF'$/,/^EOF$/{p;/^EOF$/q;}" "$here/../forced.md" | sed '1d;$d' > cubic-linear-damper.ini
fig forced-pwc-50mm "$J" frc --model quarter-car-pwc --road sine:amplitude=50mm --freq 0.5:4 --plot "$work/forced-pwc-50mm.png"
fig forced-linear-damper-50mm "$J" frc --model cubic-linear-damper.ini --road sine:amplitude=50mm --freq 1.5:3.5 --plot "$work/forced-linear-damper-50mm.png"
fig forced-rom-cubic-20mm "$J" frc --model cubic-linear-damper.ini --road sine:amplitude=20mm --freq 0.5:4 --method rom --plot "$work/forced-rom-cubic-20mm.png"
fig forced-full-car-z "$J" frc --model full-car-pwl --road sine:amplitude=10mm --speed 20 --freq 0.5:3 --coord z --plot "$work/forced-full-car-z.png"
# docs/nnm-methods.md
if [ "$methods" -eq 1 ]; then "$here/nnm_methods.sh" "$J" "$out" > /dev/null; fi
echo "figures written to $out"

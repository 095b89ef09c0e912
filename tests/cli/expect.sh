# Sourced by the CLI tests: expect STATUS PATTERN -- command... runs the command and counts a
# pass when it exits with STATUS and prints exactly one line "jounce: error: ..." on stderr
# that matches the extended regular expression PATTERN; pass and fail hold the counts, ok and
# bad add to them; try and refused count a command's success and its refusal (exit 2);
# refuse_each runs a table of refused options; network writes a network model file; scratch makes a folder removed at exit ($dir)
# and enters it, tmpdir one ($tmp) without entering it; die fails and stops; PY is the Python
# with NumPy and SciPy.
pass=${pass:-0} fail=${fail:-0}
PY=/usr/bin/python3
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
# tmpdir: a scratch folder $tmp removed at exit, without entering it.
tmpdir() {
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
}
# die MESSAGE: a FAIL line and the end of the script (for checks the rest depends on).
die() {
  echo "FAIL: $*"
  exit 1
}
# network FILE MASSES ELEMENT...: a network model file, MASSES "name=kg ..." and each ELEMENT
# "name: key = value; key = value; ..." (the form of tests/peer/peer_run.py's network()).
network() {
  local f=$1 m e
  {
    printf '[model]\ntype = network\n'
    for m in $2; do printf '[mass.%s]\nmass = %s\n' "${m%%=*}" "${m#*=}"; done
    shift 2
    for e in "$@"; do printf '[element.%s]\n%s\n' "${e%%: *}" "${e#*: }" | sed 's/; /\n/g'; done
  } > "$f" || die "cannot write $f"
}
scratch() {
  dir=$(mktemp -d)
  trap 'rm -rf "$dir"' EXIT
  cd "$dir" || exit 1
}
expect() {
  local want=$1 pattern=$2
  shift 3
  local err rc
  err=$("$@" 2>&1 >/dev/null)
  rc=$?
  local lines
  lines=$(printf '%s\n' "$err" | grep -c .)
  if [ "$rc" -eq "$want" ] && printf '%s' "$err" | grep -qE -- "$pattern" && [ "$lines" -eq 1 ] &&
     printf '%s' "$err" | grep -q '^jounce: error: '; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1))
    echo "FAIL: $* -> status $rc (want $want), stderr: $err (want /$pattern/)"
  fi
}
# try command...: a pass when the command succeeds, else a fail naming it.
try() { if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $*"; fi; }
# refused PATTERN command...: the command exits 2 with one error line matching PATTERN.
refused() {
  local pattern=$1
  shift
  expect 2 "$pattern" -- "$@"
}
# refuse_each PROGRAM WORDS CASE...: each CASE "ARGS|PATTERN" runs PROGRAM with WORDS and ARGS
# (both split on blanks) and --out "$tmp/x.csv": it must be refused (exit 2, one error line
# matching PATTERN) and write neither $tmp/x.csv nor $tmp/x.json (WORDS may ask for that one).
refuse_each() {
  local program=$1 words=$2 a args pat
  shift 2
  for a in "$@"; do
    args=${a%%|*} pat=${a#*|}
    # shellcheck disable=SC2086
    expect 2 "$pat" -- "$program" $words $args --out "$tmp/x.csv"
    if [ -e "$tmp/x.csv" ] || [ -e "$tmp/x.json" ]; then
      fail=$((fail + 1))
      echo "FAIL: $args wrote an output"
      rm -f "$tmp/x.csv" "$tmp/x.json"
    fi
  done
}

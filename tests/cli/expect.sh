# Sourced by the CLI tests: expect STATUS PATTERN -- command... runs the command and counts a
# pass when it exits with STATUS and prints exactly one line "jounce: error: ..." on stderr
# that matches the extended regular expression PATTERN; pass and fail hold the counts, ok and
# bad add to them; scratch makes a folder removed at exit ($dir) and enters it; PY is the
# Python with NumPy and SciPy.
pass=${pass:-0} fail=${fail:-0}
PY=/usr/bin/python3
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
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

#!/usr/bin/env bash
# docs/tools/check_docs.py can fail: a page whose prose quotes a number the program does not
# print, or quotes one its text does not hold, or whose "check: run" block does not run, is
# reported and exits 1; --update rewrites the stale number in the check and in the text, and
# the page then passes. The program is jounce itself (its `--help` default of --zeno-events).
# Usage: docs_check_self.sh PATH/TO/jounce SOURCE_DIR
set -u
J=$(realpath "$1")
check=("/usr/bin/python3" "$(realpath "$2")/docs/tools/check_docs.py")
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fails=0
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
page() { # page DEFAULT_IN_TEXT DEFAULT_IN_CHECK
  cat > "$dir/p.md" <<MD
The watch stops after more than $1 switches.
<!-- check: prose
jounce simulate --help | grep -e '--zeno-events'
=>
--zeno-events N ... (default {$2})
-->
MD
}
page 50 50
"${check[@]}" "$J" "$dir/p.md" > "$dir/out" || bad "a right page fails: $(cat "$dir/out")"
page 51 51
"${check[@]}" "$J" "$dir/p.md" > "$dir/out" && bad "a stale number passes"
grep -q "quoted: --zeno-events N ... (default 51)" "$dir/out" || bad "the stale number is not named: $(cat "$dir/out")"
"${check[@]}" --update "$J" "$dir/p.md" > /dev/null
grep -q "more than 50 switches" "$dir/p.md" && grep -q "(default {50})" "$dir/p.md" ||
  bad "--update did not rewrite the text and the check: $(cat "$dir/p.md")"
"${check[@]}" "$J" "$dir/p.md" > "$dir/out" || bad "the updated page fails: $(cat "$dir/out")"
page 40 50
"${check[@]}" "$J" "$dir/p.md" > "$dir/out" && bad "a number the text does not hold passes"
grep -q "50 is not written in the text above the check" "$dir/out" || bad "not named: $(cat "$dir/out")"
printf '<!-- check: run -->\n```sh\njounce simulate --model no-such-model --t-end 1\n```\n' > "$dir/r.md"
"${check[@]}" "$J" "$dir/r.md" > "$dir/out" && bad "a command that fails passes"
grep -q "a command does not run as written" "$dir/out" || bad "not named: $(cat "$dir/out")"
printf '```sh\njounce models\n```\n' > "$dir/r.md"
"${check[@]}" --all-blocks "$J" "$dir/r.md" > "$dir/out" && bad "an unchecked block passes --all-blocks"
[ "$fails" = 0 ] && echo "docs_check_self: ok"
exit $((fails > 0))

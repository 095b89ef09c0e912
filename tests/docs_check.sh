#!/usr/bin/env bash
# The docs against the program (issue 11 "Also"): every command output docs/guide.md quotes is
# rerun and compared line by line (docs/tools/check_docs.py), and every figure the docs show is
# remade by docs/tools/figures.sh and drawn by the same gnuplot script as the committed one.
# This is docs-vs-program consistency: the docs quote jounce.
# Usage: docs_check.sh PATH/TO/jounce SOURCE_DIR
set -u
J=$(realpath "$1")
src=$(realpath "$2")
fresh=$(mktemp -d)
trap 'rm -rf "$fresh"' EXIT
rc=0
/usr/bin/python3 "$src/docs/tools/check_docs.py" "$J" "$src/docs/guide.md" "$src/docs/validation.md" "$src/docs/settle.md" "$src/docs/road.md" "$src/docs/semiactive.md" "$src/docs/forced.md" || rc=1
"$src/docs/tools/figures.sh" "$J" "$fresh" --no-nnm-methods > /dev/null 2>&1 || { echo "FAIL: figures.sh"; rc=1; }
/usr/bin/python3 "$src/docs/tools/check_docs.py" --figures "$fresh" "$src/docs/figures" "$src"/docs/*.md || rc=1
exit $rc

#!/usr/bin/env bash
# The docs against the program (issue 11 "Also"): every command output docs/guide.md quotes is
# rerun and compared line by line (docs/tools/check_docs.py), and every figure the docs show is
# remade by docs/tools/figures.sh and drawn by the same gnuplot script as the committed one.
# This is docs-vs-program consistency: the docs quote jounce.
# The numbers in the prose of the pages (docs/tools/check_docs.py's "check: prose" comments)
# are rerun too, and README.md's commands run as written (every one, or skipped with a reason;
# those of MPI and of the Python package when this build has them).
# Usage: docs_check.sh PATH/TO/jounce SOURCE_DIR [MPI PYTHON]   (ON/OFF: what the build has)
set -u
J=$(realpath "$1")
src=$(realpath "$2")
lacks=()
[ "${3:-OFF}" = ON ] || lacks+=(--skip mpirun)
[ "${4:-OFF}" = ON ] || lacks+=(--skip /usr/bin/python3)
fresh=$(mktemp -d)
trap 'rm -rf "$fresh"' EXIT
rc=0
/usr/bin/python3 "$src/docs/tools/check_docs.py" "$J" "$src/docs/guide.md" "$src/docs/validation.md" "$src/docs/settle.md" "$src/docs/road.md" "$src/docs/semiactive.md" "$src/docs/models.md" "$src/docs/theory.md" "$src/docs/forced.md" || rc=1
/usr/bin/python3 "$src/docs/tools/check_docs.py" --all-blocks "${lacks[@]}" "$J" "$src/README.md" || rc=1
"$src/docs/tools/figures.sh" "$J" "$fresh" --no-nnm-methods > /dev/null 2>&1 || { echo "FAIL: figures.sh"; rc=1; }
/usr/bin/python3 "$src/docs/tools/check_docs.py" --figures "$fresh" "$src/docs/figures" "$src"/docs/*.md || rc=1
exit $rc

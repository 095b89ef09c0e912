#!/usr/bin/env bash
# The docs against the program (issue 11 "Also"), in two parts that ctest runs side by side:
#   outputs  every command output docs/guide.md, validation.md, settle.md, road.md and
#            semiactive.md quote is rerun and compared line by line (docs/tools/check_docs.py),
#            and every figure the docs show is remade by docs/tools/figures.sh and drawn by the
#            same gnuplot script as the committed one;
#   prose    the numbers in the text of models.md, theory.md, nnm-methods.md, limits.md,
#            cli.md, errors.md and conventions.md (the presets' tables) (check_docs.py's
#            "check: prose" comments) are rerun, and
#            README.md's commands run as written (every one, or skipped with its reason; those
#            of MPI and of the Python package when this build has them).
# This is docs-vs-program consistency: the docs quote jounce.
# Usage: docs_check.sh PATH/TO/jounce SOURCE_DIR [MPI PYTHON [outputs|prose]]
#        (MPI, PYTHON: ON/OFF, what the build has; both parts without the last argument)
set -u
J=$(realpath "$1")
src=$(realpath "$2")
part=${5:-all}
lacks=()
[ "${3:-OFF}" = ON ] || lacks+=(--skip mpirun)
[ "${4:-OFF}" = ON ] || lacks+=(--skip /usr/bin/python3)
check=("/usr/bin/python3" "$src/docs/tools/check_docs.py")
rc=0
if [ "$part" != prose ]; then
  fresh=$(mktemp -d)
  trap 'rm -rf "$fresh"' EXIT
  "${check[@]}" "$J" "$src"/docs/{guide,validation,settle,road,semiactive,forced}.md || rc=1
  "$src/docs/tools/figures.sh" "$J" "$fresh" --no-nnm-methods > /dev/null 2>&1 || { echo "FAIL: figures.sh"; rc=1; }
  "${check[@]}" --figures "$fresh" "$src/docs/figures" "$src"/docs/*.md || rc=1
fi
if [ "$part" != outputs ]; then
  "${check[@]}" "$J" "$src"/docs/{models,theory,nnm-methods,limits,cli,errors,conventions}.md || rc=1
  "${check[@]}" --all-blocks "${lacks[@]}" "$J" "$src/README.md" || rc=1
fi
exit $rc

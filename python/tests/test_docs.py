"""docs/python.md against the package: docs_check's own checks (docs/tools/check_docs.py) on
the binding's page, which docs_check cannot run since it needs the Python package this build
made. Every ```sh block followed by an output block is rerun and the quote compared (numbers to
a relative 1e-6; timings -- numbers before "ms", and the fields a `<!-- check: ignore-field=N
-->` names -- skipped; "..." lines left out), and every `<!-- check: prose` comment reruns its
commands and finds the numbers the text quotes. The commands run in a scratch folder where
build/ is this build (build/python the package) and python/ the source tree's, so that the
page's commands work as written."""
import os
import sys
import tempfile

SRC = os.path.abspath(os.environ.get("JOUNCE_SOURCE_DIR",
                                     os.path.join(os.path.dirname(__file__), "..", "..")))
BUILD = os.path.abspath(os.environ.get("JOUNCE_BUILD_DIR", os.path.join(SRC, "build")))
sys.path.insert(0, os.path.join(SRC, "docs", "tools"))
import check_docs  # noqa: E402


def test_python_md_quotes_and_prose(capsys):
    page = os.path.join(SRC, "docs", "python.md")
    text = open(page).read()
    quoted = sum(1 for b in check_docs.blocks(text) if b[0] == "out")
    prose = len(check_docs.prose_blocks(text.split("\n")))
    assert quoted >= 3 and prose >= 3  # the timing scripts, the overhead script; the prose
    with tempfile.TemporaryDirectory() as work:
        os.symlink(BUILD, os.path.join(work, "build"))
        os.symlink(os.path.join(SRC, "python"), os.path.join(work, "python"))
        os.makedirs(os.path.join(work, "docs"))
        os.symlink(os.path.join(SRC, "docs", "tools"), os.path.join(work, "docs", "tools"))
        bad = check_docs.check_page(page, work, False, False)
    out = capsys.readouterr().out
    assert bad == 0, out
    assert out.count(": ok") == quoted + prose, out  # every check ran, none was skipped

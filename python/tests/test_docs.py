"""docs/python.md's quoted outputs: every ```sh block followed by an output block is rerun and
its output compared with the quote by docs_check's own rules (docs/tools/check_docs.py: the
numbers to a relative 1e-6, timings -- numbers before "ms", and the fields a
`<!-- check: ignore-field=N -->` names -- skipped, "..." lines left out). docs_check itself
runs without the Python package, so the binding's page is checked here, where it is built:
the commands run from the source tree with PYTHONPATH at this build's package."""
import os
import subprocess
import sys

SRC = os.environ.get("JOUNCE_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD = os.environ.get("JOUNCE_BUILD_DIR", os.path.join(SRC, "build"))
sys.path.insert(0, os.path.join(SRC, "docs", "tools"))
import check_docs  # noqa: E402


def quoted_runs(page):
    """(line, commands, quoted output, directive) for every sh block with an output after it."""
    last_sh = None
    for kind, start, _end, body, directive in check_docs.blocks(open(page).read()):
        if kind == "sh":
            last_sh = body
        elif kind == "out" and last_sh is not None:
            yield start, last_sh, body, directive


def test_python_md_outputs():
    page = os.path.join(SRC, "docs", "python.md")
    runs = list(quoted_runs(page))
    assert len(runs) >= 3  # the two timing scripts and the overhead script
    env = dict(os.environ, PYTHONPATH=os.path.join(os.path.abspath(BUILD), "python"))
    problems = []
    for line, commands, quoted, directive in runs:
        script = "\n".join(commands).replace("PYTHONPATH=build/python ", "")
        p = subprocess.run(["bash", "-c", script], cwd=SRC, env=env, capture_output=True,
                           text=True)
        assert p.returncode == 0, f"docs/python.md:{line}: {script}: {p.stderr}"
        bad, _ = check_docs.compare(quoted, p.stdout.split("\n"), directive)
        problems += [f"docs/python.md:{line}: {b}" for b in bad]
    assert not problems, "\n".join(problems)

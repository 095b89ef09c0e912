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


def public_signatures():
    """'jounce.NAME(args)' for every function of jounce.__all__ and 'Class.NAME(args)' for every
    public method of its classes (without self or cls), as inspect.signature writes them."""
    import inspect

    import jounce
    out = []
    for name in jounce.__all__:
        obj = getattr(jounce, name)
        if inspect.isfunction(obj):
            out.append((f"jounce.{name}", inspect.signature(obj)))
        elif inspect.isclass(obj) and not issubclass(obj, BaseException):
            for mname, m in sorted(vars(obj).items()):
                f = m.__func__ if isinstance(m, (classmethod, staticmethod)) else m
                if mname.startswith("_") or not inspect.isfunction(f):
                    continue
                sig = inspect.signature(f)
                if not isinstance(m, staticmethod):  # self or cls
                    sig = sig.replace(parameters=list(sig.parameters.values())[1:])
                out.append((f"{name}.{mname}", sig))
    return out


def test_every_function_and_argument_listed():
    """docs/python.md's reference block lists every public function and method with its
    signature as it is (no more, no fewer), and every argument is described in the page's
    prose (named in backticks, as `name` or `name=...`)."""
    import re
    text = open(os.path.join(SRC, "docs", "python.md")).read()
    start = text.index("<!-- reference: every function -->")
    body = text[start:].split("```python\n", 1)[1].split("```", 1)[0]
    listed = [line for line in body.split("\n") if line.strip()]
    want = [f"{name}{sig}" for name, sig in public_signatures()]
    assert sorted(listed) == sorted(want)
    prose = text[:start]
    missing = sorted({f"{name}: {p}" for name, sig in public_signatures()
                      for p in sig.parameters
                      if not re.search(r"`[^`]*\b%s\b[^`]*`" % re.escape(p), prose)})
    assert not missing, missing

"""Install: `pip install ./python` offline into a virtual environment that sees Debian's
NumPy, and `cmake --install` beside the library; in both, the issue's one-liner runs from a
clean environment (no PYTHONPATH, no LD_LIBRARY_PATH)."""
import os
import shutil
import subprocess
import sys

import pytest

ONE_LINER = ("import jounce; print(jounce.simulate(jounce.Model.preset('full-car-pwl'), "
             "ic={'z': 0.1}, t_end=5).events)")


def env_of(**extra):
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "LD_LIBRARY_PATH", "PIP_INDEX_URL", "PIP_EXTRA_INDEX_URL")}
    env.update(extra)
    return env


def dirs():
    build, src = os.environ.get("JOUNCE_BUILD_DIR"), os.environ.get("JOUNCE_SOURCE_DIR")
    if not build or not src:
        pytest.fail("JOUNCE_BUILD_DIR and JOUNCE_SOURCE_DIR must be set (ctest sets them)")
    return build, src


def check_one_liner(python, env):
    p = subprocess.run([python, "-c", ONE_LINER], capture_output=True, text=True, env=env,
                       cwd="/")
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("Events(") and "guard crossings)" in p.stdout.splitlines()[0]
    assert "suspension1" in p.stdout


def test_pip_install_offline_in_a_venv(tmp_path):
    build, src = dirs()
    venv = tmp_path / "venv"
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", venv],
                   check=True)
    pkg = tmp_path / "python"  # a copy: pip builds in the tree it is given
    shutil.copytree(os.path.join(src, "python"), pkg,
                    ignore=shutil.ignore_patterns("build", "*.egg-info", "*.so", "__pycache__"))
    env = env_of(JOUNCE_BUILD_DIR=build, JOUNCE_INCLUDE_DIR=os.path.join(src, "include"),
                 PIP_NO_INDEX="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    p = subprocess.run([venv / "bin" / "pip", "install", "--no-build-isolation", "--no-index",
                        str(pkg)], capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stdout + p.stderr
    check_one_liner(str(venv / "bin" / "python"), env_of())


def test_cmake_install_beside_the_library(tmp_path):
    build, _ = dirs()
    prefix = tmp_path / "prefix"
    p = subprocess.run(["cmake", "--install", build, "--prefix", prefix], capture_output=True,
                       text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    site = [d for d in prefix.glob("lib*/python3*/dist-packages")]
    assert len(site) == 1 and (site[0] / "jounce" / "__init__.py").exists()
    check_one_liner(sys.executable, env_of(PYTHONPATH=str(site[0])))

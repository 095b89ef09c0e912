"""Builds the jounce Python package: the C extension jounce._jounce over libjounce's public API.

Where libjounce comes from, in this order:
  1. JOUNCE_PREFIX=<prefix>: an installed copy (<prefix>/include, <prefix>/lib);
  2. pkg-config jounce (cmake --install puts jounce.pc in <prefix>/lib/pkgconfig);
  3. JOUNCE_BUILD_DIR=<dir>, or else ../build: a CMake build tree beside this directory
     (headers from ../include, or from JOUNCE_INCLUDE_DIR).
The extension is linked with an RPATH to the library's directory, so nothing else is needed
at run time. Offline: pip install --no-build-isolation ./python (Debian's setuptools, NumPy).
"""
import os
import shutil
import subprocess

import numpy
from setuptools import Extension, setup

HERE = os.path.dirname(os.path.abspath(__file__))


def pkgconfig(*args):
    if not shutil.which("pkg-config"):
        return None
    try:
        out = subprocess.run(["pkg-config", *args, "jounce"], check=True, capture_output=True,
                             text=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    return out.split()


def locate():
    prefix = os.environ.get("JOUNCE_PREFIX")
    if prefix:
        lib = os.path.join(prefix, "lib")
        return [os.path.join(prefix, "include")], [lib]
    cflags, libs = pkgconfig("--cflags-only-I"), pkgconfig("--libs-only-L")
    if cflags is not None and libs is not None and os.environ.get("JOUNCE_BUILD_DIR") is None:
        return [f[2:] for f in cflags], [f[2:] for f in libs]
    build = os.environ.get("JOUNCE_BUILD_DIR", os.path.join(HERE, "..", "build"))
    build = os.path.abspath(build)
    if not os.path.exists(os.path.join(build, "libjounce.so")):
        raise SystemExit(
            "jounce: libjounce.so not found: build the library first (cmake -S . -B build && "
            "cmake --build build), or set JOUNCE_PREFIX to an installed prefix or "
            "JOUNCE_BUILD_DIR to a build tree")
    include = os.environ.get("JOUNCE_INCLUDE_DIR", os.path.join(HERE, "..", "include"))
    return [os.path.abspath(include)], [build]


include_dirs, library_dirs = locate()
ext = Extension(
    "jounce._jounce",
    sources=["jounce/_module.c", "jounce/_sim.c", "jounce/_analysis.c", "jounce/_forced.c",
             "jounce/_figures.c"],
    include_dirs=include_dirs + [numpy.get_include()],
    library_dirs=library_dirs,
    runtime_library_dirs=library_dirs,
    libraries=["jounce"],
    extra_compile_args=["-std=c11", "-D_GNU_SOURCE", "-Wall", "-Wextra"],
)

setup(
    name="jounce",
    version="0.1.0",
    description="Event-driven simulation of piecewise-smooth suspensions (libjounce binding)",
    packages=["jounce"],
    ext_modules=[ext],
    python_requires=">=3.9",
    install_requires=["numpy"],
)

"""Builds the observer's C step as the extension ``vibtool.observer._observer`` (the rest is in
pyproject.toml). Installing from source needs a C compiler."""

import sys

from setuptools import Extension, setup

CSRC = "vibtool/observer/csrc/"
# The exact IEEE operations of vibtool/observer/loop.py, so the same bits: no contraction
# into FMA, no fast-math (vibtool_observer.c says why); MSVC's /fp:precise does the same.
FLAGS = ["/O2", "/fp:precise"] if sys.platform == "win32" else ["-O2", "-ffp-contract=off"]

setup(
    ext_modules=[
        Extension(
            "vibtool.observer._observer",
            sources=[CSRC + "pymodule.c", CSRC + "vibtool_observer.c"],
            depends=[CSRC + "vibtool_observer.h"],
            include_dirs=[CSRC],
            extra_compile_args=FLAGS,
        )
    ]
)

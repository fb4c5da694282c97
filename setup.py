"""Builds the observer's C step as the extension ``_vibtool_observer`` (the rest is in
pyproject.toml). Installing from source needs a C compiler.

The extension is a top-level module, not inside ``vibtool/``, so that a source checkout
run in place (``pip install .`` then ``python -m pytest`` in the clone, whose own
``vibtool/`` comes first on ``sys.path`` and holds no build) still finds the installed
build; ``python setup.py build_ext --inplace`` puts one at the checkout's root.
"""

import sys

from setuptools import Extension, setup

CSRC = "vibtool/observer/csrc/"
# The exact IEEE operations of tests/kernel_reference.py, so the same bits: no contraction
# into FMA, no fast-math (vibtool_observer.c says why); MSVC's /fp:precise does the same.
FLAGS = ["/O2", "/fp:precise"] if sys.platform == "win32" else ["-O2", "-ffp-contract=off"]

setup(
    ext_modules=[
        Extension(
            "_vibtool_observer",
            sources=[CSRC + "pymodule.c", CSRC + "vibtool_observer.c"],
            depends=[CSRC + "vibtool_observer.h"],
            include_dirs=[CSRC],
            extra_compile_args=FLAGS,
        )
    ]
)

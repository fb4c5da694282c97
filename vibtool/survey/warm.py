"""Imported once by the server that local survey workers fork from, so that each starts ready.

Importing this module is its work: it imports what reading and observing a log
needs (the observer's C kernel loads with it, in about a millisecond), and the
tabular readers' libraries, which the readers import on first use: pandas and pyarrow's
Parquet reader cost about 0.5 s, which each worker would otherwise pay again on
its first log. :mod:`~vibtool.survey.executors` names it in
:func:`multiprocessing.set_forkserver_preload`, so every worker, and every
worker started again after one died, inherits all of it instead of paying it
again; the cost is paid once per survey, before the first worker starts.
"""

from __future__ import annotations

import pandas  # noqa: F401  (the CSV and Parquet readers' frames)
import pyarrow.parquet  # noqa: F401

from . import run  # noqa: F401  (the workers' entry point, the readers and the observer)

__all__: list[str] = []

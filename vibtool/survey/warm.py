"""Imported once by the server that local survey workers fork from, so that each starts ready.

Importing this module is its work: it imports what reading and observing a log
needs and runs the observer once on a made-up signal, which loads the compiled
kernel (a process's first call of it costs about a second, more than surveying
a log of thousands of samples). It also imports the tabular readers'
libraries, which the readers import on first use: pandas and pyarrow's
Parquet reader cost about 0.5 s, which each worker would otherwise pay again on
its first log. :mod:`~vibtool.survey.executors` names it in
:func:`multiprocessing.set_forkserver_preload`, so every worker, and every
worker started again after one died, inherits all of it instead of paying it
again; the cost is paid once per survey, before the first worker starts.
"""

from __future__ import annotations

import numpy as np
import pandas  # noqa: F401  (the CSV and Parquet readers' frames)
import pyarrow.parquet  # noqa: F401

from ..observer.config import preset
from ..observer.offline import observe
from . import run  # noqa: F401  (the workers' entry point, and the readers it imports)

__all__: list[str] = ["WARM_SAMPLES"]

#: Samples of the made-up signal: as many as a large log, whichever path that takes.
WARM_SAMPLES = 200_000

_t = np.arange(WARM_SAMPLES) / 500.0
observe(_t, np.sin(2 * np.pi * 20 * _t), preset("slider"))
del _t

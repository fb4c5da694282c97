"""Imported once by the server that local survey workers fork from (and by Dask workers,
``--preload``), so that each starts with the readers' libraries and the kernel loaded:
pandas and pyarrow's Parquet reader cost about 0.5 s, which each worker would pay again.
"""

from __future__ import annotations

import pandas  # noqa: F401  (the CSV and Parquet readers' frames)
import pyarrow.parquet  # noqa: F401

from . import run  # noqa: F401  (the workers' entry point, the readers and the observer)

__all__: list[str] = []

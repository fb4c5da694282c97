"""Loaded once by the forkserver local workers fork from, and by Dask workers (``--preload``):
the readers' libraries (pandas, pyarrow: about 0.5 s) and the kernel, not again per worker."""

from __future__ import annotations

import pandas  # noqa: F401  (the CSV and Parquet readers' frames)
import pyarrow.parquet  # noqa: F401

from . import run  # noqa: F401  (the workers' entry point, the readers and the observer)

__all__: list[str] = []

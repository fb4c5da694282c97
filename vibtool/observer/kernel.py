"""The compiled observer kernel: :func:`vibtool.observer.loop.observe_loop` compiled by numba.

Importing this module imports numba (about half a second with loading the
cached machine code), so only what runs the compiled loop imports it, when
:func:`~vibtool.observer.engine.run_observer` decides to. The algorithm, the
state layout and :class:`~vibtool.observer.loop.KernelState` are in
:mod:`vibtool.observer.loop`; :func:`~vibtool.observer.engine.run_observer`
with ``compiled=True`` runs this kernel. The per-sample
pure-Python path in :mod:`vibtool.observer.streaming` performs the same
floating-point operations in the same order, so it is bit-identical too.
"""

from __future__ import annotations

from numba import njit

from .loop import observe_loop

__all__ = ["observe_chunk"]

#: The loop compiled (cached on disk beside :mod:`vibtool.observer.loop`).
observe_chunk = njit(cache=True, nogil=True)(observe_loop)

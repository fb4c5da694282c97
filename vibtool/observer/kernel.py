"""The compiled observer kernel: :func:`vibtool.observer.loop.observe_loop` compiled by numba.

Importing this module imports numba (about half a second with loading the
cached machine code), so only what runs the compiled loop imports it, when
:func:`~vibtool.observer.engine.run_observer` decides to. The algorithm, the
state layout and :class:`~vibtool.observer.loop.KernelState` (re-exported
here) are in :mod:`vibtool.observer.loop`. The per-sample
pure-Python path in :mod:`vibtool.observer.streaming` performs the same
floating-point operations in the same order, so it is bit-identical too.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .loop import (
    F_BACKSUM,
    F_LASTT,
    F_LASTY,
    F_V,
    I_HAVELAST,
    I_HEAD,
    I_LASTK,
    I_MAXH,
    I_MAXT,
    I_MID,
    I_MINH,
    I_MINT,
    I_N,
    I_TAIL,
    N_FSTATE,
    N_ISTATE,
    KernelState,
    observe_loop,
    run_loop,
    state_bytes,
)

# Re-exported: the state layout and its arrays have always been imported from here.
__all__ = [
    "F_BACKSUM",
    "F_LASTT",
    "F_LASTY",
    "F_V",
    "I_HAVELAST",
    "I_HEAD",
    "I_LASTK",
    "I_MAXH",
    "I_MAXT",
    "I_MID",
    "I_MINH",
    "I_MINT",
    "I_N",
    "I_TAIL",
    "N_FSTATE",
    "N_ISTATE",
    "KernelState",
    "observe_chunk",
    "run_kernel",
    "state_bytes",
]

#: The loop compiled (cached on disk beside :mod:`vibtool.observer.loop`).
observe_chunk = njit(cache=True, nogil=True)(observe_loop)


def run_kernel(
    state: KernelState,
    t: np.ndarray,
    y: np.ndarray,
    h: int,
    w: int,
    scale: float,
    saturation: float,
    rise_step: float,
    fall_step: float,
    v_min: float,
    v_max: float,
    eta_min: float,
    min_amp: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Advance ``state`` over ``t, y`` with the compiled loop; return ``(raw, index, eta, kind)``.

    :func:`~vibtool.observer.engine.run_observer` with ``compiled=True``.

    Parameters
    ----------
    state : KernelState
        Carried from the previous call; updated in place.
    t, y : ndarray
        Times (s) and values.
    h, w : int
        Half the narrow window and the wide window, in samples.
    scale, saturation, rise_step, fall_step, v_min, v_max, eta_min, min_amp : float
        The observer's parameters; ``min_amp`` is the amplitude deadband (0: off).

    Returns
    -------
    tuple of ndarray
        ``index_raw``, ``index``, ``eta`` and ``kind``, one per sample.
    """
    params = (scale, saturation, rise_step, fall_step, v_min, v_max, eta_min, min_amp)
    return run_loop(observe_chunk, state, t, y, h, w, params)

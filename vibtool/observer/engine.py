"""Which observer loop runs: compiled (numba) or interpreted, by what it would cost.

:func:`vibtool.observer.loop.observe_loop` runs compiled
(:mod:`vibtool.observer.kernel`) or interpreted, with the same bits and the
same state either way. Loading the compiled kernel costs a process about half
a second (importing numba and loading its cached machine code), which the
interpreted loop, at about a microsecond a sample, only spends over some
hundreds of thousands of samples. So a process runs the loop interpreted
until it has run :data:`PYTHON_SAMPLES` samples that way, and compiled from
then on, at once for a run of that many samples, and whenever the kernel is
already loaded: a small log never imports numba, and a process that observes
many small logs (a survey, a tuning search) pays at most about twice what
loading the kernel costs. ``benchmarks/bench_startup.py`` measures the crossover.
"""

from __future__ import annotations

import sys

import numpy as np

from .loop import KernelState, observe_loop, run_loop

__all__ = ["PYTHON_SAMPLES", "compiled_for", "run_observer"]

#: Samples a process runs through the interpreted loop before it loads the
#: compiled kernel (about a fifth of a second of interpreted work; loading the
#: kernel costs about half a second).
PYTHON_SAMPLES = 200_000

_interpreted = [0]  # samples this process has run through the interpreted loop


def compiled_for(samples: int) -> bool:
    """Whether to run ``samples`` more samples compiled (True) or interpreted (False).

    Compiled once the kernel is loaded in this process, for a run of
    :data:`PYTHON_SAMPLES` samples or more, and once the interpreted runs of
    this process would reach :data:`PYTHON_SAMPLES` in all. A False answer
    counts the samples as run interpreted.

    Parameters
    ----------
    samples : int
        The samples about to be run.

    Returns
    -------
    bool
    """
    if "vibtool.observer.kernel" in sys.modules:
        return True
    if _interpreted[0] + samples >= PYTHON_SAMPLES:
        return True
    _interpreted[0] += samples
    return False


def run_observer(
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
    *,
    compiled: bool | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Advance ``state`` over ``t, y``; return ``(raw, index, eta, kind)`` arrays.

    ``kind[i]`` is the kind (1, -1, 0) of sample ``n_i - h``, decided at the i-th
    input. ``min_amp`` is the amplitude deadband in signal units (0: off, the
    paper's observer): a pair of consecutive extrema with ``|dy| < min_amp`` adds 0.

    Parameters
    ----------
    state : KernelState
        Carried from the previous call (sized for ``h`` and ``w``); updated in place.
    t, y : ndarray
        Times (s) and values, checked (:func:`~vibtool.observer.offline.check_samples`).
    h, w : int
        Half the narrow window and the wide window, in samples.
    scale, saturation, rise_step, fall_step, v_min, v_max, eta_min, min_amp : float
        The observer's parameters (see :func:`~vibtool.observer.offline.kernel_limits`).
    compiled : bool, optional
        Run the compiled kernel (True) or the interpreted loop (False); by
        default as :func:`compiled_for` decides. Both give the same bits.

    Returns
    -------
    tuple of ndarray
        ``index_raw``, ``index``, ``eta`` (float64) and ``kind`` (int8), one per sample.
    """
    params = (scale, saturation, rise_step, fall_step, v_min, v_max, eta_min, min_amp)
    if compiled is None:
        compiled = compiled_for(int(np.size(t)))
    if compiled:
        from .kernel import observe_chunk

        return run_loop(observe_chunk, state, t, y, h, w, params)
    return run_loop(observe_loop, state, t, y, h, w, params, views=True)

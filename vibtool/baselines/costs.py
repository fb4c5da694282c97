"""The cost per sample of each observer, measured in the run that compares them.

Offline: a whole-array call, in ns per sample. Streaming: one call per sample
through a pure-Python loop, in us per sample, over the first
:data:`STREAM_TIMING_SAMPLES` samples. Each figure is the best of a few
repeats, and the observers are timed back to back, so their ratios hold on the
machine that ran them.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Mapping, Sequence
from functools import partial

import numpy as np

__all__ = ["REPEATS", "STREAM_TIMING_SAMPLES", "Streamer", "best_time", "observer_costs"]

#: Samples timed one call at a time (a pure-Python loop per observer; enough for a stable figure).
STREAM_TIMING_SAMPLES = 5000
#: Timings are the best of this many runs.
REPEATS = 3

#: How to time an observer one sample at a time: a factory of its ``update``, and its inputs.
Streamer = tuple[Callable[[], Callable[..., object]], Sequence[np.ndarray]]


def best_time(func: Callable[[], object], repeats: int) -> float:
    """The shortest wall time of ``repeats`` calls of ``func``.

    Parameters
    ----------
    func : callable
        Called without arguments.
    repeats : int
        How many calls to time.

    Returns
    -------
    float
        Seconds (``inf`` if ``repeats`` < 1).
    """
    best = math.inf
    for _ in range(repeats):
        start = _time.perf_counter()
        func()
        best = min(best, _time.perf_counter() - start)
    return best


def _stream_loop(make: Callable[[], Callable[..., object]], columns: list[list[float]]) -> None:
    """Feed a fresh observer one sample per call, from Python floats as a caller would."""
    update = make()
    for args in zip(*columns, strict=True):
        update(*args)


def observer_costs(
    samples: int,
    runners: Mapping[str, Callable[[], object]],
    streamers: Mapping[str, Streamer],
    repeats: int = REPEATS,
    stream_samples: int = STREAM_TIMING_SAMPLES,
) -> tuple[dict[str, float], dict[str, float]]:
    """Offline ns/sample and streaming us/sample of each observer, measured now, back to back.

    Parameters
    ----------
    samples : int
        How many samples each offline run processes.
    runners : mapping
        Observer name to a call that runs it over the whole arrays.
    streamers : mapping
        Observer name to a :data:`Streamer`: a fresh observer's ``update`` is
        called once per sample with one value of each input.
    repeats : int
        Each figure is the best of this many runs.
    stream_samples : int
        How many samples (from the start) the per-sample timings use.

    Returns
    -------
    offline, stream : dict
        Observer name to ns per sample, and to us per sample.
    """
    offline = {name: best_time(run, repeats) / samples * 1e9 for name, run in runners.items()}
    stream = {}
    for name, (make, columns) in streamers.items():
        cols = [c[:stream_samples].tolist() for c in columns]
        m = len(cols[0])
        stream[name] = best_time(partial(_stream_loop, make, cols), repeats) / m * 1e6
    return offline, stream

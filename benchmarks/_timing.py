"""What the benchmark scripts share: timing by the best of several runs."""

from __future__ import annotations

import time
from collections.abc import Callable


def best_of(repeats: int, func: Callable[[], object]) -> float:
    """The shortest wall time (s) of ``repeats`` calls of ``func``.

    The best, not the mean: on a shared machine other work only ever adds time.
    """
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        best = min(best, time.perf_counter() - start)
    return best

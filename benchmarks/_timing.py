"""What the benchmark scripts share: timing by the best of several runs, and the
environment of a whole process that loads modules as an installed package does."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def installed_env(prefix: str | Path) -> dict[str, str]:
    """This environment with the tree first on the path and its modules byte-compiled
    once into ``prefix`` (``PYTHONPYCACHEPREFIX``), as an installed package has them:
    without, every process compiles vibtool's modules again (0.15-0.3 s)."""
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = str(prefix)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def best_of(
    repeats: int, func: Callable[[], object], clock: Callable[[], float] = time.perf_counter
) -> float:
    """The shortest time (s, wall unless ``clock`` says otherwise) of ``repeats`` calls of ``func``.

    The best, not the mean: on a shared machine other work only ever adds time.
    """
    best = float("inf")
    for _ in range(repeats):
        start = clock()
        func()
        best = min(best, clock() - start)
    return best

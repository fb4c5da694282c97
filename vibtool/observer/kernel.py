"""The observer's one compiled loop, ``csrc/vibtool_observer.c``, over numpy arrays.

Its state, ring buffers included, is one ``bytearray`` (it pickles and compares as bytes;
the extension checks it before every use). There is no slower fallback.
"""

from __future__ import annotations

import numpy as np

try:
    import _vibtool_observer as _observer
except ImportError as exc:  # pragma: no cover - a build problem, not a code path
    raise ImportError(
        "vibtool's observer extension (_vibtool_observer) is not built: install "
        "vibtool with pip, which compiles it (a C compiler is needed), or in a source "
        "checkout run `python setup.py build_ext --inplace`"
    ) from exc

#: Bytes of the state's fixed part (``vib_observer``); the ring buffers follow it.
HEADER_BYTES: int = _observer.HEADER_BYTES

#: ``step(state, t, y)``: one sample; ``(index_raw, index, eta)``, or None if rejected
#: (a time not after the last one or not finite, or a value not finite).
step = _observer.step

#: ``header(state)``: the state's counters and sums (``n``, ``v``, ``kind``, ``last_time``...).
header = _observer.header


def _pow2_at_least(n: int) -> int:
    return 1 << max(n - 1, 0).bit_length()


def state_bytes(h: int, w: int) -> int:
    """Bytes of state for windows of any size: the C ``vib_size`` where it can hold them."""
    return HEADER_BYTES + 8 * (6 * _pow2_at_least(2 * h + 1) + 3 * _pow2_at_least(w + 1))


def new_state(h: int, w: int, params: tuple[float, ...]) -> bytearray:
    """A fresh state for ``h``, ``w`` and :func:`~vibtool.observer.offline.kernel_params`."""
    state = bytearray(state_bytes(h, w))
    _observer.init(state, h, w, *params)
    return state


def run(
    state: bytearray, t: np.ndarray, y: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Advance ``state`` over checked float64 samples; ``(raw, index, eta, kind)``, where
    ``kind[i]`` is the kind (1, -1, 0) of sample ``n_i - h``, decided at the i-th input."""
    n = t.shape[0]
    raw, index, eta = np.empty(n), np.empty(n), np.empty(n)
    kind = np.empty(n, dtype=np.int8)
    done = _observer.run(state, t, y, raw, index, eta, kind)
    if done != n:  # the callers check first; a miss here is a bug, not bad input
        raise AssertionError(f"the observer kernel refused checked sample {done}")
    return raw, index, eta, kind


def recent(state: bytearray, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Times and values of the last ``m`` samples seen (``m <= 2h + 1``), oldest first."""
    t, y = np.empty(m), np.empty(m)
    got = _observer.recent(state, t, y)
    return t[:got], y[:got]

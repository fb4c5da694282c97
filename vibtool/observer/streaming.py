"""The streaming observer: one sample or one chunk at a time, constant memory.

:class:`StreamingObserver` holds the state of the observer between calls (the
narrow window's monotonic deques and last ``h + 1`` samples, the extremum pairs
of the wide window, the rate limiter's output), in the spirit of ``scipy.signal.lfilter``'s ``zi``/``zf``.
It reuses the previous window's results (section 3.3 of the paper): each new
sample decides one candidate extremum and updates the index in O(1) amortised
work, instead of rescanning the wide window.

* :meth:`StreamingObserver.update` is a per-sample pure-Python step (no call
  into compiled code, so it is cheap per call);
* :meth:`StreamingObserver.process` runs a chunk through the compiled kernel
  and returns a :class:`~vibtool.observer.timeline.StreamChunk`, which also
  places the extrema decided in it (they may lie in the previous chunk).

Both perform the same floating-point operations in the same order as
:func:`vibtool.observe`, so whole-array, chunked and sample-by-sample runs give
bit-identical timelines, and calls of both kinds can be mixed freely.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from ..errors import DataError
from .config import ObserverConfig
from .engine import run_observer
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
    KernelState,
)
from .offline import check_samples, kernel_limits, kernel_windows
from .timeline import StreamChunk
from .visibility import check_rate
from .windows import WindowSizes, window_sizes

# StreamChunk is defined in .timeline; re-exported here, where it has always been imported from.
__all__ = ["StreamChunk", "StreamingObserver"]


class StreamingObserver:
    """Vibration observer state that advances one sample or one chunk at a time.

    Parameters
    ----------
    config : ObserverConfig
        Observer parameters.
    sample_period : float
        ``T_s`` in seconds. A stream's median step is not known in advance, so it
        is given (``1 / rate``, or the median step of a warm-up block).

    Raises
    ------
    ConfigError
        If the windows do not fit the sample period, or holding them would
        take more than :data:`~vibtool.observer.budget.MEMORY_BUDGET`.

    Examples
    --------
    >>> from vibtool import StreamingObserver, preset
    >>> obs = StreamingObserver(preset("slider"), sample_period=0.002)
    >>> raw, index, eta = obs.update(0.0, 0.1)
    >>> eta
    1.0
    """

    def __init__(self, config: ObserverConfig, sample_period: float) -> None:
        self.config = config
        check_rate(config, float(sample_period))
        self.windows: WindowSizes = window_sizes(
            config.wide_window, config.narrow_window, float(sample_period)
        )
        # a stream may last as long as its windows: they are held whole, within the budget
        kernel_windows(self.windows)
        self._h = self.windows.half_narrow
        self._w = self.windows.wide
        self._j = self.windows.narrow
        self._scale = config.scale
        self._sat, self._rise, self._fall = kernel_limits(config, float(sample_period))
        self._vmin, self._vmax, self._etamin = config.v_min, config.v_max, config.eta_min
        self._minamp = config.min_amplitude
        self._last_time = -math.inf
        #: Kind (1, -1, 0) of the sample decided by the last :meth:`update` call.
        self.last_kind = 0
        self._kernel: KernelState | None = None
        self._init_python_state()

    # -- state -----------------------------------------------------------------
    def _init_python_state(self) -> None:
        self._n = 0
        self._recent: deque[tuple[float, float]] = deque(maxlen=self._h + 1)
        self._maxq: deque[tuple[int, float]] = deque()
        self._minq: deque[tuple[int, float]] = deque()
        self._firsts: deque[int] = deque()  # first extremum of each pair in the window
        self._front: list[float] = []  # suffix sums, head of the window on top
        self._back: list[float] = []  # pair terms not yet folded into the front
        self._backsum = 0.0
        self._lastk = 0
        self._havelast = False
        self._lastt = 0.0
        self._lasty = 0.0
        self._v = 0.0

    @property
    def samples_seen(self) -> int:
        """How many samples have been processed."""
        return int(self._kernel.istate[I_N]) if self._kernel is not None else self._n

    @property
    def index(self) -> float:
        """The current (rate-limited) index."""
        return float(self._kernel.fstate[F_V]) if self._kernel is not None else self._v

    def _to_kernel_state(self) -> KernelState:
        ks = KernelState(self._h, self._w)
        rmask = ks.ring_t.shape[0] - 1
        n = self._n
        for i, (ti, yi) in enumerate(self._recent, start=n - len(self._recent)):
            ks.ring_t[i & rmask] = ti
            ks.ring_y[i & rmask] = yi
        for queue, idx_arr, val_arr in (
            (self._maxq, ks.maxq, ks.maxv),
            (self._minq, ks.minq, ks.minv),
        ):
            for pos, (idx, val) in enumerate(queue):
                idx_arr[pos] = idx
                val_arr[pos] = val
        nfront = len(self._front)
        for pos, suf in enumerate(reversed(self._front)):
            ks.pair_suf[pos] = suf
        for pos, d in enumerate(self._back, start=nfront):
            ks.pair_d[pos] = d
        for pos, first in enumerate(self._firsts):
            ks.pair_first[pos] = first
        ks.istate[
            [I_N, I_MAXH, I_MAXT, I_MINH, I_MINT, I_HEAD, I_MID, I_TAIL, I_LASTK, I_HAVELAST]
        ] = [
            n,
            0,
            len(self._maxq),
            0,
            len(self._minq),
            0,
            nfront,
            len(self._firsts),
            self._lastk,
            int(self._havelast),
        ]
        ks.fstate[[F_BACKSUM, F_LASTT, F_LASTY, F_V]] = [
            self._backsum,
            self._lastt,
            self._lasty,
            self._v,
        ]
        return ks

    def _from_kernel_state(self, ks: KernelState) -> None:
        rmask = ks.ring_t.shape[0] - 1
        pmask = ks.pair_d.shape[0] - 1
        ist = [int(x) for x in ks.istate]
        n = ist[I_N]
        self._n = n
        self._recent = deque(
            (
                (float(ks.ring_t[i & rmask]), float(ks.ring_y[i & rmask]))
                for i in range(max(0, n - self._h - 1), n)
            ),
            maxlen=self._h + 1,
        )
        self._maxq = deque(
            (int(ks.maxq[p & rmask]), float(ks.maxv[p & rmask]))
            for p in range(ist[I_MAXH], ist[I_MAXT])
        )
        self._minq = deque(
            (int(ks.minq[p & rmask]), float(ks.minv[p & rmask]))
            for p in range(ist[I_MINH], ist[I_MINT])
        )
        head, mid, tail = ist[I_HEAD], ist[I_MID], ist[I_TAIL]
        self._firsts = deque(int(ks.pair_first[p & pmask]) for p in range(head, tail))
        self._front = [float(ks.pair_suf[p & pmask]) for p in range(mid - 1, head - 1, -1)]
        self._back = [float(ks.pair_d[p & pmask]) for p in range(mid, tail)]
        self._lastk = ist[I_LASTK]
        self._havelast = bool(ist[I_HAVELAST])
        self._backsum, self._lastt, self._lasty, self._v = (float(x) for x in ks.fstate)

    def _python_mode(self) -> None:
        if self._kernel is not None:
            self._from_kernel_state(self._kernel)
            self._kernel = None

    def _kernel_mode(self) -> KernelState:
        if self._kernel is None:
            self._kernel = self._to_kernel_state()
        return self._kernel

    # -- stepping --------------------------------------------------------------
    def update(self, t: float, y: float) -> tuple[float, float, float]:
        """Advance by one sample; return ``(index_raw, index, eta)`` for it.

        The kind of the sample decided by this step (``h`` samples back) is
        then in :attr:`last_kind`.

        Parameters
        ----------
        t : float
            The sample's time (s), after every time seen so far.
        y : float
            The signal's value.

        Returns
        -------
        tuple of float
            ``(index_raw, index, eta)`` at this sample.

        Raises
        ------
        DataError
            If ``t`` does not exceed the previous time or a value is not finite.
        """
        if self._kernel is not None:
            self._python_mode()
        t = float(t)
        y = float(y)
        if not t > self._last_time or t == math.inf:
            raise DataError(
                f"times must strictly increase: sample {self.samples_seen} has t = {t!r} s "
                f"after t = {self._last_time!r} s"
            )
        if y - y != 0.0:  # NaN or +-inf
            raise DataError(f"signal value {y!r} at sample {self.samples_seen} is not finite")
        self._last_time = t
        n = self._n
        h = self._h
        maxq = self._maxq
        while maxq and maxq[-1][1] < y:
            maxq.pop()
        maxq.append((n, y))
        if maxq[0][0] <= n - self._j:
            maxq.popleft()
        minq = self._minq
        while minq and minq[-1][1] > y:
            minq.pop()
        minq.append((n, y))
        if minq[0][0] <= n - self._j:
            minq.popleft()
        recent = self._recent
        recent.append((t, y))
        kind = 0
        k = n - h
        if k >= h:
            tk, yk = recent[0]
            is_max = yk == maxq[0][1]
            is_min = yk == minq[0][1]
            if is_max != is_min:
                kind = 1 if is_max else -1
                if self._havelast and self._lastk >= n - self._w:
                    dy = abs(yk - self._lasty)
                    # amplitude deadband, as in the kernel: strict <, term exactly 0.0
                    d = 0.0 if dy < self._minamp else dy / (tk - self._lastt)
                    self._firsts.append(self._lastk)
                    self._back.append(d)
                    self._backsum = self._backsum + d
                self._lastk = k
                self._lastt = tk
                self._lasty = yk
                self._havelast = True
        self.last_kind = kind
        firsts = self._firsts
        front = self._front
        oldest = n - self._w
        while firsts and firsts[0] < oldest:
            firsts.popleft()
            if not front:
                self._flip()
            front.pop()
        if not firsts:
            raw = 0.0
        elif not front:
            raw = self._scale * self._backsum
        else:
            raw = self._scale * (front[-1] + self._backsum)
        target = raw if raw < self._sat else self._sat
        v = self._v
        step = target - v
        if step > self._rise:
            v = v + self._rise
        elif step < -self._fall:
            v = v - self._fall
        else:
            v = target
        self._v = v
        self._n = n + 1
        if v <= self._vmin:
            eta = 1.0
        elif v >= self._vmax:
            eta = 0.0
        else:
            eta = (self._vmax - v) / (self._vmax - self._vmin)
        if eta < self._etamin:
            eta = self._etamin
        return raw, v, eta

    def _flip(self) -> None:
        """Fold the back terms into suffix sums on the front stack (two-stack queue)."""
        back = self._back
        front = self._front
        acc = back[-1]
        front.append(acc)
        for i in range(len(back) - 2, -1, -1):
            acc = back[i] + acc
            front.append(acc)
        back.clear()
        self._backsum = 0.0

    def process(self, t: np.ndarray, y: np.ndarray) -> StreamChunk:
        """Advance by a chunk of samples through the compiled kernel.

        Parameters
        ----------
        t : array_like
            Sample times (s), strictly increasing and after every time seen so far.
        y : array_like
            Signal values, as many as ``t``.

        Returns
        -------
        StreamChunk
            ``index_raw, index, eta`` per sample, the decided extremum kinds, and
            the extrema decided in this chunk with their times and values.

        Raises
        ------
        DataError
            If a time does not exceed the previous one or a value is not finite.
        """
        t, y = check_samples(t, y)
        if t.size == 0:
            empty = np.empty(0)
            kind = np.empty(0, dtype=np.int8)
            return StreamChunk(t, y, empty, empty, empty, kind, self.windows, empty, empty)
        if not t[0] > self._last_time:
            raise DataError(
                f"times must strictly increase: sample {self.samples_seen} has t = "
                f"{float(t[0])!r} s after t = {self._last_time!r} s"
            )
        ks = self._kernel_mode()
        lead_t, lead_y = self._lead(ks)  # before the kernel moves the ring on
        raw, index, eta, kind = run_observer(
            ks,
            t,
            y,
            self._h,
            self._w,
            self._scale,
            self._sat,
            self._rise,
            self._fall,
            self._vmin,
            self._vmax,
            self._etamin,
            self._minamp,
        )
        self._last_time = float(t[-1])
        self.last_kind = int(kind[-1])
        return StreamChunk(t, y, raw, index, eta, kind, self.windows, lead_t, lead_y)

    def _lead(self, ks: KernelState) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the last ``h`` samples seen (fewer at the start), from the kernel's ring."""
        n = int(ks.istate[I_N])
        size = ks.ring_t.shape[0]  # a power of two, more than h
        start = max(n - self._h, 0) & (size - 1)
        stop = start + min(self._h, n)
        if stop <= size:  # slices, not fancy indexing: this runs once per chunk
            return ks.ring_t[start:stop].copy(), ks.ring_y[start:stop].copy()
        wrap = stop - size
        return (
            np.concatenate((ks.ring_t[start:], ks.ring_t[:wrap])),
            np.concatenate((ks.ring_y[start:], ks.ring_y[:wrap])),
        )

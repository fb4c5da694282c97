"""The streaming observer: the kernel's state carried between calls (as ``lfilter``'s
``zi``/``zf``), so whole-array, chunked and sample-by-sample runs give the same bits."""

from __future__ import annotations

import numpy as np

from ..errors import DataError
from . import kernel
from .config import ObserverConfig
from .offline import check_samples, kernel_params, kernel_windows
from .timeline import StreamChunk
from .windows import WindowSizes, check_rate, window_sizes

_step = kernel.step  # one global lookup a call: update() is the per-sample path


class StreamingObserver:
    """Vibration observer state that advances one sample or one chunk at a time.

    Parameters
    ----------
    config : ObserverConfig
        Observer parameters.
    sample_period : float
        ``T_s`` in seconds: a stream's median step is not known in advance
        (``1 / rate``, or the median step of a warm-up block).

    Raises
    ------
    ConfigError
        If the windows do not fit the sample period or the memory budget.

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
        params = kernel_params(config, float(sample_period))
        self._state = kernel.new_state(self.windows.half_narrow, self.windows.wide, params)

    @property
    def last_kind(self) -> int:
        """Kind (1, -1, 0) of the sample decided by the last step (``h`` samples back)."""
        return int(kernel.header(self._state)["kind"])

    def update(self, t: float, y: float) -> tuple[float, float, float]:
        """Advance by one sample at time ``t`` (s) of value ``y``; return its
        ``(index_raw, index, eta)``.

        DataError if ``t`` is not after the previous time or a value is not finite.
        """
        out = _step(self._state, t, y)
        if out is None:
            raise self._refused(float(t), float(y))
        return out

    def _refused(self, t: float, y: float) -> DataError:
        # the kernel refused the sample and left the state as it was
        state = kernel.header(self._state)
        last = state["last_time"]
        if not t > last or t - t != 0.0:
            return DataError(
                f"times must strictly increase: sample {state['n']} has t = {t!r} s "
                f"after t = {last!r} s"
            )
        return DataError(f"signal value {y!r} at sample {state['n']} is not finite")

    def process(self, t: np.ndarray, y: np.ndarray) -> StreamChunk:
        """Advance by a chunk of samples (times after every time seen so far); return its
        timeline rows and the extrema decided in it.

        DataError if a time is not after the previous one or a value is not finite.
        """
        t, y = check_samples(t, y)
        if t.size and not t[0] > kernel.header(self._state)["last_time"]:
            raise self._refused(float(t[0]), float(y[0]))
        # the last h samples, before the kernel moves its ring on
        lead_t, lead_y = kernel.recent(self._state, self.windows.half_narrow if t.size else 0)
        raw, index, eta, kind = kernel.run(self._state, t, y)
        return StreamChunk(
            t, y, raw, index, eta, kind, self.windows, lead_time=lead_t, lead_value=lead_y
        )

"""From a table of logged columns to one clean, evenly sampled signal.

:mod:`~vibtool.series.request` (what is asked, what comes back),
:mod:`~vibtool.series.naming` (the conventions a family of logs names its
columns by, which the readers supply), :mod:`~vibtool.series.columns` (column
choice), :mod:`~vibtool.series.clock` (the time model: one zero for a run),
:mod:`~vibtool.series.timebase` (times in seconds),
:mod:`~vibtool.series.cells`, :mod:`~vibtool.series.cleaning` (NaN policy,
repeated samples, increasing times), :mod:`~vibtool.series.sampling` (jitter,
gaps, resampling), :mod:`~vibtool.series.builder` (:class:`SampleBuilder`,
:func:`signal_from_frame`), and :mod:`~vibtool.series.segments` (``T0:T1``
segments of a log).
"""

"""From a log's columns to one clean, evenly sampled signal.

:mod:`~vibtool.series.request` (what is asked, what comes back),
:mod:`~vibtool.series.columns` (column choice and naming conventions),
:mod:`~vibtool.series.clock` (times in seconds, and the time model: one zero
for a run), :mod:`~vibtool.series.sampling` (rate, jitter, gaps, bounds),
:mod:`~vibtool.series.whole` (rows to a :class:`~vibtool.series.request.Signal`),
:mod:`~vibtool.series.units` and :mod:`~vibtool.series.segments` (``T0:T1``).
"""

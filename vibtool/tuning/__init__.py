"""Parameters for the observer: Table 1 from a band, or fitted to a labelled log.

``table1`` (the paper's Table 1); for ``tune --from``: ``fromlog`` (the two entry
points), ``spectra`` (Welch spectra, bands, peaks), ``samples`` (the segments'
samples), ``search`` (narrow window and deadband), ``thresholds`` (V_min, V_max,
rate limits), ``verify``, ``survey`` (a log without segments), ``result``,
``report`` (the words), ``outputs`` (the files) and ``plot`` (the figures).
Nothing is imported here, so that numpy and scipy load only when needed.
"""

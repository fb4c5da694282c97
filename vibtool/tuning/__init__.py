"""Parameters for the observer: Table 1 from a band, or fitted to a labelled log.

:mod:`.table1` (the paper's Table 1); for ``tune --from``: :mod:`.fromlog` (the
entry points and the survey of a log without segments), :mod:`.spectra` (Welch
spectra, bands, peaks), :mod:`.search` (the segments' samples, the narrow window
and deadband, thresholds and rate limits), :mod:`.verify`, :mod:`.result`,
:mod:`.report` (the words), :mod:`.outputs` (the files) and :mod:`.plot` (the
figures). Nothing is imported here, so that numpy and scipy load only when needed.
"""

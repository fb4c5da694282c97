"""Parameters for the observer: Table 1 from a band (:mod:`.table1`), or fitted to a log (:mod:`.fromlog`).

Nothing is imported here, so that numpy and scipy load only when needed.
"""

"""Parameters for the observer: Table 1 from a band, or fitted to a labelled log."""

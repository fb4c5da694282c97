"""From a log's columns to one clean, evenly sampled signal, on the run's one time axis."""

"""An analysis end to end: a log in, the observer (or a baseline) run over it,
timeline, extrema, figure and summary out; offline or streaming."""

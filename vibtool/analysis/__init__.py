"""An analysis end to end: a log in, the observer (or a baseline) over it, the outputs out."""

"""From a table of logged columns to one clean, evenly sampled signal: column choice,
time parsing, cleaning, jitter and gaps."""

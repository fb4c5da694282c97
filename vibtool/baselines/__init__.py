"""The alternatives the paper is judged against (passivity, spectral) and the
comparison of all three on labelled data."""

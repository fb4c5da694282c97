"""The alternatives the paper is judged against, and the comparison of all three on labelled data.

:mod:`.passivity` (the passivity observer and its controller's damping),
:mod:`.spectral` (the frequency-domain observer, a sliding FFT), :mod:`.plot`
(their figures), :mod:`.compare` (``compare_log`` and ``compare_scenarios``: the
labelled cases, the judging and the timing) and :mod:`.report`. The submodules
are not imported here, so that importing one of them does not load the others.
"""

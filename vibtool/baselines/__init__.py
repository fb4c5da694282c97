"""The alternatives the paper is judged against (passivity, spectral) and the
comparison of all three on labelled data.

* :mod:`.passivity`: the passivity observer and its controller's damping;
* :mod:`.spectral`: the frequency-domain observer (sliding FFT);
* :mod:`.plot`: figures of their timelines (``PassivityResult.plot``,
  ``SpectralResult.plot``);
* :mod:`.compare`: ``compare_log`` and ``compare_scenarios``, which run the
  three observers on :mod:`.cases`, judge them (:mod:`.judge`), time them
  (:mod:`.costs`) and report (:mod:`.report`).

The submodules are not imported here, so that importing one of them does not
load the others.
"""

"""Closed-loop checks before deployment: the paper's plants, a person's arm, the loop,
its metrics and a verdict.

Nothing is imported here (numpy and the observer load only when a submodule is
used). The modules, from the bottom up:

* :mod:`.names`: the choice lists (plants, axes, scenarios, strategies) and ``T_s``;
* plants, frozen parameters and pure step functions: :mod:`.common`,
  :mod:`.section5` (Fig. 7), :mod:`.axis` (one axis held by a person),
  :mod:`.prototypes` (slider and IAD), :mod:`.noise`, :mod:`.modes`;
* what a run is: :mod:`.scenarios`, :mod:`.strategies`, :mod:`.loop`;
* results: :mod:`.timeline` (:class:`SimulationRun`), :mod:`.metrics`,
  :mod:`.comparison`, :mod:`.verdict`, :mod:`.report`;
* :mod:`.request`, :mod:`.engine` (``simulate``, ``simulate_run``),
  :mod:`.files` (timeline and figure files), :mod:`.plot` (figures).

:mod:`.run` and :mod:`.plants` re-export the names they held before the split.
"""

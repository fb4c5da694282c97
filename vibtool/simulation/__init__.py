"""Closed-loop checks before deployment: the paper's plants, a person's arm, the loop, a verdict.

Nothing is imported here (numpy and the observer load only when a submodule is
used). From the bottom up: :mod:`.names` (the choice lists, ``T_s``), the plants
(:mod:`.plants`, :mod:`.section5`), what a run is (:mod:`.run`), :mod:`.metrics`,
:mod:`.report` (comparisons and the check), :mod:`.request`, :mod:`.engine`
(``simulate``, ``simulate_run``), :mod:`.files` and :mod:`.plot`.
"""

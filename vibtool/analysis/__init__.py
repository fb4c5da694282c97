"""An analysis end to end: a log in, the observer (or a baseline) run over it,
timeline, extrema, figure and summary out; offline or streaming.

:mod:`.plan` checks the outputs first; :mod:`.offline`, :mod:`.stream` and
:mod:`.baselines` do the work; :mod:`.pipeline` is the online observer behind
a stream; :mod:`.inputs` reads several columns and the given ``T_s``.
"""

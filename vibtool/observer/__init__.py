"""The paper's observer (sections 3-4): parameters, windows, the compiled kernel,
whole-array and streaming runs, their timeline (:mod:`.timeline`) and its summary."""

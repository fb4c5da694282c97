"""What results become: the result protocol (:mod:`.result`), the output planner (:mod:`.plan`),
atomic files, column writers, figures, progress, and the timeline as messages where robotics
viewers look (:mod:`.channels`, :mod:`.mcapout`, :mod:`.bagout`, :mod:`.merge`, :mod:`.live`)."""

"""What results become: the result protocol (:mod:`.result`), the output planner
(:mod:`.plan`), atomic files, column writers, figures and progress."""

"""What results become: the result protocol (:mod:`.result`), the output planner
(:mod:`.plan`), atomic files, column writers, figures and progress, and the
timeline as messages where robotics viewers look: the channels (:mod:`.channels`),
MCAP (:mod:`.mcapout`), a ROS 2 bag (:mod:`.bagout`) and a copy of an MCAP log
with them added (:mod:`.merge`)."""

"""Message logs: ROS 1 bags, ROS 2 bags and MCAP, on one :class:`~.reader.MessageReader` base.

``rosmsg`` knows ROS types and field paths; ``_fastcdr`` and ``_cdrstore`` are
the fixed-offset path for CDR messages of one length.
"""

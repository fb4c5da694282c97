"""Message logs: ROS 1 bags, ROS 2 bags and MCAP, on one :class:`~.reader.MessageReader` base."""

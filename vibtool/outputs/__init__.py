"""What results become: tables (CSV, JSON, Parquet), figures, message files (MCAP, a ROS 2
bag, a merged copy) and the Foxglove live view, planned and written atomically."""

"""Logs that are tables: delimited text (CSV and its dialects, ``ros2 topic echo --csv``) and Parquet."""

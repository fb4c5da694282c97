"""What results become: atomic files, timeline writers, summaries, figures, progress."""

"""Closed-loop checks before deployment: the paper's plants, a person's arm, the loop, a verdict."""

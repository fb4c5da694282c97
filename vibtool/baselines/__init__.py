"""The paper's baselines and ``compare``; nothing imported, so one does not load the others."""

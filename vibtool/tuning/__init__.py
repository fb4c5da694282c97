"""Observer parameters: Table 1 from a band, or fitted to a log; nothing imported, for start-up."""

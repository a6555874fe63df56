"""The controller comparison and what it reports: the comparison (comparison), its per-episode rows (episodes),
their statistics (stats) and the figures (plots)."""

"""The controller comparison: its episodes (rollouts), the table's figures (comparison), its files (reports), the
per-episode rows (episodes), their statistics (stats) and the figures (plots)."""

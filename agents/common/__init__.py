"""Low-level helpers every room uses: hostile-file reading and atomic writes (files), progress lines (progress),
the machine's cores and CPU (machine), the named plants (plants)."""

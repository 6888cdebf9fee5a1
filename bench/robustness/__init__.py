"""Robustness, measured: offsets, bad inputs through the CLI, peak memory against the budget,
the small-glass picture, and Esc latency and film memory of big renders."""

"""Frames and tiles of one frame on a Dask cluster or in this process, and what a worker
renders with. May import: everything in core but core.cli."""

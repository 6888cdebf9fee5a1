"""What drives a render: the back end's choice and warm-up, the memory budget, the chunk loop,
presets, progressive refinement. May import: everything but core.distributed and core.cli."""

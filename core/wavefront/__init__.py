"""What every back end shares: rays and their media, ray offsets, the film, per-sample buffers,
stats, adaptive refinement, the effect plan. May import: core.scene, core.nodes, top level."""

"""Scene input and output: scene files and their JSON Schema, bundles, path confinement.
May import: core.scene, core.nodes and core's top-level modules."""

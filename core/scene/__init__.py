"""The scene model: Scene, materials and their perturbations, lights, camera, world and
environment, images, procedural meshes. May import: core's top-level modules, core.nodes."""

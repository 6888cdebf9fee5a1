"""Shader node programs: per-hit colour computations compiled from Blender node trees
(addon/export/shader_nodes) and run by core/nodes/reference.py or core/kernels/nodes.py.
May import: core's top-level modules only."""
from .program import ProgramBuilder, ShaderProgram, Val, scaled_program

__all__ = ["ProgramBuilder", "ShaderProgram", "Val", "scaled_program"]

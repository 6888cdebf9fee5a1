"""Shader node trees → per-object constants and per-hit core shader programs."""
from .compiler import NodeCompiler
from .context import ObjectContext, context_of, object_random

__all__ = ["NodeCompiler", "ObjectContext", "context_of", "object_random"]

"""Embree behind one small interface: which library this process uses, and handing it meshes
with cancel. May import: core's top-level modules only."""

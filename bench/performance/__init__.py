"""What rendering costs in time: throughput, kernels stage by stage, effects, the Blender
side, distribution on Dask, and the smaller cost probes of docs/performance.md."""

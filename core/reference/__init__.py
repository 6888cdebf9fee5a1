"""The NumPy float64 reference back end: intersection, shading, scattering, glossy lobes,
perturbed normals, the stages. May import: wavefront, scene, embree, nodes, top level."""

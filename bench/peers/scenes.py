"""The bundled scenes the peers render, as peers.py and the LuxCore worker (luxcore.py) load
them: one place, so that a renderer started in a process of its own sees the same scene."""
from __future__ import annotations

from pathlib import Path

from core.io.scenefile import load_scene_with_settings
from core.scene.generators import uv_sphere

ROOT = Path(__file__).resolve().parents[2]
SCENES = ("three_spheres", "three_spheres_mesh", "glass_stack", "terrain")
# three_spheres_mesh: the three spheres as smooth meshes of this many segments x rings
# (3 x 25,280 triangles), so that both renderers intersect triangles, not analytic spheres.
MESH_SPHERE = (160, 80)


def load(name: str, w: int, h: int):
    """A bundled scene at w x h, or its tessellated variant (`<scene>_mesh`)."""
    base = name.removesuffix("_mesh")
    scene, defaults = load_scene_with_settings(ROOT / "scenes" / f"{base}.json")
    scene.camera = scene.camera.with_resolution(w, h)
    if name.endswith("_mesh"):
        spheres, scene.spheres = scene.spheres, []
        for s in spheres:
            v, t, n, uv = uv_sphere(s.center, s.radius, *MESH_SPHERE)
            scene.add_mesh(v, t, material=s.material, normals=n, uvs=uv)
    return scene, defaults

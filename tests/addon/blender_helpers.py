"""Helpers of the add-on tests, which run inside Blender through the bpy wheel.

The checkout is loaded the way Blender loads the extension: as a package named `whitted`
(a symlink to the repository root), registered once per session and unregistered at the
end, since bpy 4.5 hangs at exit while a Python render engine is still registered.
"""
import math
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
bpy = pytest.importorskip("bpy", reason="the add-on tests need the bpy wheel (make setup)")
from mathutils import Vector  # noqa: E402

_LINK_DIR = Path(tempfile.mkdtemp(prefix="whitted-addon-"))
(_LINK_DIR / "whitted").symlink_to(ROOT, target_is_directory=True)
sys.path.insert(0, str(_LINK_DIR))
sys.path.insert(0, str(ROOT / "tests" / "support"))   # cycles_domain: Cycles set up as Whitted


def render_pixels(sc, tmp_path, name="render"):
    """Render the scene with its engine and read the pixels back linear, row 0 at the top."""
    path = tmp_path / f"{name}-{sc.render.engine.lower()}.exr"
    sc.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    from cycles_domain import read_render
    return read_render(path)


def add_camera(sc, location, target, ortho_scale=None, lens=50.0):
    cam = bpy.data.cameras.new("camera")
    if ortho_scale is not None:
        cam.type = "ORTHO"
        cam.ortho_scale = ortho_scale
    cam.lens = lens
    obj = bpy.data.objects.new("camera", cam)
    obj.location = location
    obj.rotation_euler = (Vector(target) - Vector(location)).to_track_quat("-Z", "Y").to_euler()
    sc.collection.objects.link(obj)
    sc.camera = obj
    return obj


def add_light(sc, kind, location=(0, 0, 3), energy=1000.0, target=None, **props):
    data = bpy.data.lights.new(kind.lower(), kind)
    data.energy = energy
    for key, value in props.items():
        setattr(data, key, value)
    obj = bpy.data.objects.new(kind.lower(), data)
    obj.location = location
    if target is not None:
        obj.rotation_euler = (Vector(target) - Vector(location)).to_track_quat("-Z", "Y").to_euler()
    sc.collection.objects.link(obj)
    return obj


def set_use_nodes(idblock, value=True):
    """Blender 5 deprecates use_nodes (always on); set it quietly where it still exists."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        if hasattr(idblock, "use_nodes"):
            idblock.use_nodes = value
        return getattr(idblock, "use_nodes", True)


def node_material(name, shader="ShaderNodeBsdfDiffuse", **inputs):
    mat = bpy.data.materials.new(name)
    set_use_nodes(mat)
    tree = mat.node_tree
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    node = tree.nodes.new(shader)
    for key, value in inputs.items():
        node.inputs[key].default_value = value
    tree.links.new(node.outputs[0], out.inputs["Surface"])
    return mat


def volume_only(idblock, output="ShaderNodeOutputMaterial", volume="ShaderNodeVolumePrincipled"):
    """Give a material or world a node tree with a Volume shader and nothing on Surface;
    returns the volume node."""
    set_use_nodes(idblock)
    tree = idblock.node_tree
    tree.nodes.clear()
    out = tree.nodes.new(output)
    node = tree.nodes.new(volume)
    tree.links.new(node.outputs[0], out.inputs["Volume"])
    return node


def add_plane(size=4.0, location=(0, 0, 0), material=None):
    bpy.ops.mesh.primitive_plane_add(size=size, location=location)
    obj = bpy.context.object
    if material is not None:
        obj.data.materials.append(material)
    return obj


def add_sphere(location, radius=1.0, material=None, segments=64, rings=32):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=segments, ring_count=rings, radius=radius,
                                         location=location)
    obj = bpy.context.object
    for poly in obj.data.polygons:
        poly.use_smooth = True
    if material is not None:
        obj.data.materials.append(material)
    return obj


def to_display(image):
    """Linear → sRGB (Blender's "Standard" view), the space Cycles' own tests compare in."""
    from whitted.core.scene.image import linear_to_srgb
    return linear_to_srgb(image[..., :3])


def use_cycles_in_whitted_domain(sc, samples):
    from cycles_domain import use_cycles_in_whitted_domain as use
    use(sc, samples)


def assert_agrees_with_cycles(sc, tmp_path, whitted_samples=16, cycles_samples=512,
                              mean_tol=0.02, pixel_tol=0.01):
    """The issue's criterion: mean within mean_tol, at most pixel_tol of the pixels off by
    more than 0.016 after sRGB (pixel_tol None: the mean alone)."""
    sc.whitted.samples = whitted_samples
    ours = render_pixels(sc, tmp_path, "whitted")
    use_cycles_in_whitted_domain(sc, cycles_samples)
    theirs = render_pixels(sc, tmp_path, "cycles")
    sc.render.engine = "WHITTED"
    m_ours, m_theirs = ours[..., :3].mean(), theirs[..., :3].mean()
    assert m_theirs > 1e-3, "the Cycles reference is black: the test scene is broken"
    assert abs(m_ours - m_theirs) <= mean_tol * m_theirs, \
        f"mean radiance: Whitted {m_ours:.5f}, Cycles {m_theirs:.5f}"
    diff = np.abs(to_display(ours) - to_display(theirs)).max(axis=2)
    off = diff > 0.016
    if pixel_tol is None:
        return ours, theirs
    if off.mean() > pixel_tol:
        np.save(tmp_path / "ours.npy", ours); np.save(tmp_path / "theirs.npy", theirs)
        print("DEBUG", tmp_path, np.argwhere(off)[:20].tolist(), diff[off][:20])
    assert off.mean() <= pixel_tol, f"{off.mean():.2%} of pixels differ by more than 0.016"
    return ours, theirs


__all__ = ["add_camera", "add_light", "add_plane", "add_sphere", "assert_agrees_with_cycles",
           "bpy", "math", "node_material", "render_pixels", "set_use_nodes", "to_display",
           "volume_only"]

"""A core.Scene as a POV-Ray 3.7 scene file, in the same units, for bench/peers/peers.py.

Axes: Whitted is right-handed with z up, POV-Ray left-handed with y up; swapping y and z
turns one into the other. Light: POV-Ray's diffuse finish has no 1/π, so pigments carry
the albedo and `diffuse` is 1/π; a point light's inverse-square falloff is POV-Ray's fade
(2 / (1 + (d/f)²), with f small) and its colour P / (8π f²), so that both give
P/(4π d²). What the models do differently is listed in docs/performance.md.
"""
from __future__ import annotations

import math

import numpy as np

import core

FADE = 0.01


def v(p) -> str:
    x, y, z = (float(c) for c in p)
    return f"<{x:.9g}, {z:.9g}, {y:.9g}>"


def rgb(c) -> str:
    r, g, b = (float(x) for x in c)
    return f"rgb <{r:.6g}, {g:.6g}, {b:.6g}>"


def texture(m: core.Material) -> str:
    lines = []
    if isinstance(m.texture, core.CheckerTexture):
        t = m.texture
        # Whitted paints color2 where floor(u)+floor(v) is odd; POV-Ray's second colour.
        lines.append(f"pigment {{ checker {rgb(t.color1)} {rgb(t.color2)} "
                     f"scale {1.0 / t.scale:.6g} }}")
    elif np.any(m.transmit > 0):
        # Filter 1: all light that is not reflected passes, tinted by the transmit colour.
        lines.append(f"pigment {{ {rgb(m.transmit)} filter 1 }}")
    else:
        lines.append(f"pigment {{ {rgb(m.diffuse)} }}")
    finish = [f"diffuse {1 / math.pi:.6g}", f"ambient {_ambient(m)}"]
    if np.any(m.specular > 0):
        # Blinn with exponent 1/roughness; the normalisation of Whitted's lobe, at its peak.
        ks = float(np.max(m.specular)) * (m.shininess + 8) / (8 * math.pi)
        finish.append(f"specular {ks:.6g} roughness {1.0 / max(m.shininess, 1.0):.6g}")
    if np.any(m.transmit > 0):
        finish.append("reflection { 0, 1 fresnel on } conserve_energy")
    elif np.any(m.reflect > 0):
        finish.append(f"reflection {{ {rgb(m.reflect)} }}")
    lines.append("finish { " + " ".join(finish) + " }")
    return "texture { " + " ".join(lines) + " }"


def material(m: core.Material) -> str:
    """Texture, and for a dielectric the interior that carries its IOR."""
    if np.any(m.transmit > 0):
        return f"{texture(m)} interior {{ ior {m.ior:.6g} }}"
    return texture(m)


def _ambient(m: core.Material) -> str:
    """POV-Ray multiplies ambient by the pigment; Whitted's ambient albedo may differ from
    the diffuse one, so the finish carries their ratio."""
    if m.ambient is None or isinstance(m.texture, core.CheckerTexture):
        return "1"
    ratio = np.where(m.diffuse > 0, m.ambient / np.where(m.diffuse > 0, m.diffuse, 1), 0)
    return rgb(ratio)


def light(l) -> str:
    if isinstance(l, core.SunLight):
        d = np.asarray(l.direction, float)
        far = -d / np.linalg.norm(d) * 1e5
        return (f"light_source {{ {v(far)} color {rgb(np.asarray(l.color) * l.strength)} "
                f"parallel point_at <0, 0, 0> }}")
    color = np.asarray(l.color) * l.power / (8 * math.pi * FADE * FADE)
    fade = f"fade_distance {FADE} fade_power 2"
    if isinstance(l, core.SpotLight):
        half = math.degrees(l.spot_size / 2)
        inner = math.degrees(math.acos(1 - (1 - math.cos(l.spot_size / 2)) * (1 - l.blend)))
        target = np.asarray(l.position) + np.asarray(l.direction)
        return (f"light_source {{ {v(l.position)} color {rgb(color)} spotlight "
                f"point_at {v(target)} radius {inner:.6g} falloff {half:.6g} tightness 0 "
                f"{fade} }}")
    if isinstance(l, core.PointLight):
        return f"light_source {{ {v(l.position)} color {rgb(color)} {fade} }}"
    raise ValueError(f"POV-Ray export: {type(l).__name__} is not exported")


def mesh(m, materials) -> str:
    out = ["mesh2 {", f"vertex_vectors {{ {len(m.vertices)},"]
    out.append(",".join(v(p) for p in m.vertices) + " }")
    if m.normals is not None:
        out.append(f"normal_vectors {{ {len(m.normals)},")
        out.append(",".join(v(n) for n in m.normals) + " }")
    ids = np.unique(m.materials)
    textures = [texture(materials[i]) for i in ids]
    out.append(f"texture_list {{ {len(ids)}, " + " ".join(textures) + " }")
    slot = {int(i): k for k, i in enumerate(ids)}
    out.append(f"face_indices {{ {len(m.triangles)},")
    out.append(",".join(f"<{a},{b},{c}>,{slot[int(t)]}"
                        for (a, b, c), t in zip(m.triangles, m.materials)) + " }")
    out.append("}")
    interiors = {materials[i].ior for i in ids if np.any(materials[i].transmit > 0)}
    if interiors:
        out.insert(-1, f"interior {{ ior {max(interiors):.6g} }}")
    return "\n".join(out)


def scene_file(scene: core.Scene, max_depth: int) -> str:
    cam = scene.camera
    aspect = cam.width / cam.height
    hfov = math.degrees(2 * math.atan(math.tan(math.radians(cam.fov_y) / 2) * aspect))
    target = cam.position + cam.forward
    parts = ["#version 3.7;",
             f"global_settings {{ assumed_gamma 1 max_trace_level {max_depth + 1} "
             f"ambient_light {rgb(scene.world.color)} }}",
             f"background {{ {rgb(scene.world.color)} }}",
             f"camera {{ perspective location {v(cam.position)} sky {v(cam.up)} "
             f"right x*{aspect:.9g} up y angle {hfov:.9g} look_at {v(target)} }}"]
    parts += [light(l) for l in scene.lights]
    for s in scene.spheres:
        parts.append(f"sphere {{ {v(s.center)}, {s.radius:.9g} {material(scene.materials[s.material])} }}")
    for p in scene.planes:
        n = np.asarray(p.normal)
        parts.append(f"plane {{ {v(n)}, {float(n @ p.point):.9g} "
                     f"{material(scene.materials[p.material])} }}")
    for m in scene.meshes:
        parts.append(mesh(m, scene.materials))
    return "\n".join(parts) + "\n"

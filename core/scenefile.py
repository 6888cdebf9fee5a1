"""Scene files: versioned JSON (docs/scene-format.md), checked key by key on load."""
from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np

from .camera import Camera
from .errors import SceneError, SceneWarning
from .generators import GENERATORS
from .lights import AreaLight, PointLight, SpotLight, SunLight
from .material import CheckerTexture, ImageTexture, Material
from .scene import Scene, World

FORMAT = "whitted-scene"
VERSION = 1

LIGHTS = {"point": PointLight, "spot": SpotLight, "sun": SunLight, "area": AreaLight}
LIGHT_KEYS = {
    "point": {"position", "color", "power", "radius", "cast_shadow", "name"},
    "spot": {"position", "color", "power", "radius", "cast_shadow", "name", "direction",
             "spot_size", "blend"},
    "sun": {"direction", "color", "strength", "cast_shadow", "name"},
    "area": {"position", "direction", "axis_u", "size_x", "size_y", "shape", "color", "power",
             "cast_shadow", "name"},
}
MATERIAL_KEYS = {"diffuse", "specular", "shininess", "reflect", "transmit", "ior", "emission",
                 "ambient", "texture"}
CAMERA_KEYS = {"eye", "target", "position", "forward", "up", "fov_y", "width", "height",
               "projection", "ortho_height", "shift_x", "shift_y", "clip_start", "clip_end"}
OBJECT_KEYS = {
    "sphere": {"type", "name", "center", "radius", "material"},
    "plane": {"type", "name", "point", "normal", "material"},
    "mesh": {"type", "name", "vertices", "triangles", "normals", "uvs", "material",
             "materials", "material_indices"},
    "generated": {"type", "name", "generator", "params", "material"},
}
TOP_KEYS = {"format", "version", "camera", "world", "materials", "objects", "lights", "render"}
RENDER_KEYS = {"samples", "max_depth", "cutoff", "area_samples", "seed", "fresnel",
               "adaptive_threshold", "max_samples"}


MISSING_TEXTURE = (1.0, 0.0, 1.0)


def _check_keys(obj, allowed: set, where: str, required: set = frozenset()) -> None:
    if not isinstance(obj, dict):
        raise SceneError(f"{where}: expected an object, got {type(obj).__name__}")
    unknown = sorted(set(obj) - allowed)
    if unknown:
        raise SceneError(f"{where}: unknown key {unknown[0]!r}; expected one of "
                         f"{', '.join(sorted(allowed))}")
    missing = sorted(required - set(obj))
    if missing:
        raise SceneError(f"{where}: missing key {missing[0]!r}")


class _Loader:
    def __init__(self, path: Path):
        self.path = path
        self.base = path.parent

    def where(self, *parts) -> str:
        return f"{self.path.name}: " + "".join(parts)

    def load(self) -> tuple[Scene, dict]:
        try:
            doc = json.loads(self.path.read_text())
        except json.JSONDecodeError as exc:
            raise SceneError(f"{self.path}: not valid JSON (line {exc.lineno}, column "
                             f"{exc.colno}: {exc.msg})") from None
        except OSError as exc:
            raise SceneError(f"{self.path}: cannot be read ({exc.strerror})") from None
        _check_keys(doc, TOP_KEYS, self.where("top level"), {"format", "version", "camera"})
        if doc["format"] != FORMAT:
            raise SceneError(self.where(f"format must be {FORMAT!r}, got {doc['format']!r}"))
        if doc["version"] != VERSION:
            raise SceneError(self.where(f"version {doc['version']!r} is not supported; this "
                                        f"build reads version {VERSION}"))
        scene = Scene()
        names = self.materials(scene, doc.get("materials", {}))
        for i, obj in enumerate(doc.get("objects", [])):
            self.object(scene, obj, i, names)
        for i, spec in enumerate(doc.get("lights", [])):
            self.light(scene, spec, i)
        scene.camera = self.camera(doc["camera"])
        world = doc.get("world", {})
        _check_keys(world, {"color"}, self.where("world"))
        scene.world = self._build(World, world, "world")
        render = doc.get("render", {})
        _check_keys(render, RENDER_KEYS, self.where("render"))
        return scene, render

    def _build(self, cls, kwargs: dict, where: str):
        try:
            return cls(**kwargs)
        except SceneError as exc:
            raise SceneError(self.where(f"{where}: {exc}")) from None

    def materials(self, scene: Scene, specs) -> dict:
        if not isinstance(specs, dict):
            raise SceneError(self.where("materials: expected an object of name → material"))
        names = {}
        for name, spec in specs.items():
            where = f"materials.{name}"
            _check_keys(spec, MATERIAL_KEYS, self.where(where))
            spec = dict(spec)
            if "texture" in spec:
                spec["texture"] = self.texture(spec["texture"], f"{where}.texture")
            names[name] = scene.add_material(self._build(Material, {**spec, "name": name}, where))
        return names

    def texture(self, spec, where: str):
        kind = spec.get("type") if isinstance(spec, dict) else None
        if kind == "checker":
            _check_keys(spec, {"type", "color1", "color2", "scale"}, self.where(where))
            return self._build(CheckerTexture, {k: v for k, v in spec.items() if k != "type"},
                               where)
        if kind == "image":
            _check_keys(spec, {"type", "path", "colorspace"}, self.where(where), {"path"})
            path = self.base / spec["path"]
            if not path.is_file():
                # Render on with Blender's stand-in for a missing image: loud magenta.
                warnings.warn(self.where(f"{where}: image file {str(path)!r} not found; "
                                         f"magenta is used instead"), SceneWarning,
                              stacklevel=2)
                return CheckerTexture(color1=MISSING_TEXTURE, color2=MISSING_TEXTURE)
            try:
                return ImageTexture.from_file(str(path), spec.get("colorspace", "sRGB"))
            except SceneError as exc:
                raise SceneError(self.where(f"{where}: {exc}")) from None
        raise SceneError(self.where(f"{where}: type must be 'checker' or 'image', got {kind!r}"))

    def material_ref(self, name, names: dict, where: str):
        if name is None:
            return None
        if name not in names:
            raise SceneError(self.where(f"{where}: material {name!r} is not defined; defined: "
                                        f"{', '.join(names) or 'none'}"))
        return names[name]

    def object(self, scene: Scene, obj, i: int, names: dict) -> None:
        kind = obj.get("type") if isinstance(obj, dict) else None
        where = f"objects[{i}]" + (f" ({kind})" if kind else "")
        if kind not in OBJECT_KEYS:
            raise SceneError(self.where(f"{where}: type must be one of "
                                        f"{', '.join(OBJECT_KEYS)}, got {kind!r}"))
        _check_keys(obj, OBJECT_KEYS[kind], self.where(where))
        name = obj.get("name", "")
        try:
            if kind == "sphere":
                scene.add_sphere(obj.get("center"), obj.get("radius"),
                                 self.material_ref(obj.get("material"), names, where), name=name)
            elif kind == "plane":
                scene.add_plane(obj.get("point"), obj.get("normal"),
                                self.material_ref(obj.get("material"), names, where), name=name)
            elif kind == "mesh":
                self.mesh(scene, obj, where, names, name)
            else:
                self.generated(scene, obj, where, names, name)
        except SceneError as exc:
            msg = str(exc)
            raise SceneError(msg if msg.startswith(self.path.name) else
                             self.where(f"{where}: {msg}")) from None

    def mesh(self, scene, obj, where, names, name):
        material = self.material_ref(obj.get("material"), names, where)
        if "material_indices" in obj:
            palette = [self.material_ref(n, names, where) for n in obj.get("materials", [])]
            idx = np.asarray(obj["material_indices"])
            if idx.size and not np.issubdtype(idx.dtype, np.integer):
                raise SceneError("material_indices must be whole numbers")
            if idx.size and (idx.min() < 0 or idx.max() >= len(palette)):
                raise SceneError(f"material_indices refer outside materials (0.."
                                 f"{len(palette) - 1})")
            material = np.asarray(palette, dtype=np.int64)[idx]
        scene.add_mesh(obj.get("vertices"), obj.get("triangles"), material,
                       normals=obj.get("normals"), uvs=obj.get("uvs"), name=name)

    def generated(self, scene, obj, where, names, name):
        gen = obj.get("generator")
        if gen not in GENERATORS:
            raise SceneError(f"generator must be one of {', '.join(GENERATORS)}, got {gen!r}")
        params = obj.get("params", {})
        try:
            verts, tris, normals, uvs = GENERATORS[gen](**params)
        except TypeError as exc:
            raise SceneError(f"params for {gen}: {exc}") from None
        mesh = scene.add_mesh(verts, tris, self.material_ref(obj.get("material"), names, where),
                              normals=normals, uvs=uvs, name=name)
        scene.meshes[mesh].source = {"generator": gen, "params": params}

    def light(self, scene: Scene, spec, i: int) -> None:
        kind = spec.get("type") if isinstance(spec, dict) else None
        where = f"lights[{i}]" + (f" ({kind})" if kind else "")
        if kind not in LIGHTS:
            raise SceneError(self.where(f"{where}: type must be one of {', '.join(LIGHTS)}, "
                                        f"got {kind!r}"))
        _check_keys(spec, LIGHT_KEYS[kind] | {"type"}, self.where(where))
        args = {k: v for k, v in spec.items() if k != "type"}
        if kind == "spot" and "spot_size" in args:
            args["spot_size"] = math.radians(args["spot_size"])   # degrees in files
        scene.add_light(self._build(LIGHTS[kind], args, where))

    def camera(self, spec) -> Camera:
        _check_keys(spec, CAMERA_KEYS, self.where("camera"))
        args = dict(spec)
        if args.get("clip_end") is None:
            args.pop("clip_end", None)
        try:
            if "target" in args or "eye" in args:
                if "position" in args or "forward" in args:
                    raise SceneError("give either eye/target or position/forward, not both")
                return Camera.look_at(args.pop("eye", (0, -8, 3)), args.pop("target", (0, 0, 0)),
                                      **args)
            return Camera(**args)
        except SceneError as exc:
            raise SceneError(self.where(f"camera: {exc}")) from None
        except TypeError as exc:
            raise SceneError(self.where(f"camera: {exc}")) from None


def load_scene_with_settings(path) -> tuple[Scene, dict]:
    """The scene and the file's "render" defaults (a dict of RenderSettings fields)."""
    return _Loader(Path(path)).load()


def load_scene(path) -> Scene:
    return load_scene_with_settings(path)[0]


# -- writing ---------------------------------------------------------------------------------
def _list(a) -> list:
    return np.asarray(a).tolist()


def _material_doc(m: Material, where: str) -> dict:
    doc = {k: _list(getattr(m, k)) for k in ("diffuse", "specular", "reflect", "transmit",
                                              "emission")}
    doc.update(shininess=m.shininess, ior=m.ior)
    if m.ambient is not None:
        doc["ambient"] = _list(m.ambient)
    if isinstance(m.texture, CheckerTexture):
        doc["texture"] = {"type": "checker", "color1": _list(m.texture.color1),
                          "color2": _list(m.texture.color2), "scale": m.texture.scale}
    elif isinstance(m.texture, ImageTexture):
        if not m.texture.path:
            raise SceneError(f"{where}: an image texture made from pixels, not a file, cannot be "
                             f"saved; use ImageTexture.from_file")
        doc["texture"] = {"type": "image", "path": str(Path(m.texture.path).resolve()),
                          "colorspace": m.texture.colorspace}
    return doc


def _light_doc(light) -> dict:
    kind = {PointLight: "point", SpotLight: "spot", SunLight: "sun", AreaLight: "area"}[type(light)]
    doc = {"type": kind}
    for key in sorted(LIGHT_KEYS[kind]):
        value = getattr(light, key)
        doc[key] = _list(value) if isinstance(value, np.ndarray) else value
    if kind == "spot":
        doc["spot_size"] = math.degrees(light.spot_size)
    return doc


def _camera_doc(cam: Camera) -> dict:
    doc = {k: _list(getattr(cam, k)) for k in ("position", "forward", "up")}
    for k in ("fov_y", "width", "height", "projection", "ortho_height", "shift_x", "shift_y",
              "clip_start"):
        doc[k] = getattr(cam, k)
    doc["clip_end"] = None if math.isinf(cam.clip_end) else cam.clip_end
    return doc


def scene_document(scene: Scene) -> dict:
    scene.validate()
    names = [m.name or f"material_{i}" for i, m in enumerate(scene.materials)]
    if len(set(names)) != len(names):
        names = [f"{n}_{i}" for i, n in enumerate(names)]
    objects = []
    for mesh in scene.meshes:
        used = np.unique(mesh.materials)
        single = {"material": names[used[0]]} if len(used) == 1 else {
            "materials": [names[i] for i in used],
            "material_indices": _list(np.searchsorted(used, mesh.materials))}
        if mesh.source is not None:
            if len(used) != 1:
                raise SceneError(f"mesh {mesh.name!r}: a generated mesh has one material")
            obj = {"type": "generated", **mesh.source, "material": names[used[0]]}
        else:
            obj = {"type": "mesh", "vertices": _list(mesh.vertices),
                   "triangles": _list(mesh.triangles), **single}
            if mesh.normals is not None:
                obj["normals"] = _list(mesh.normals)
            if mesh.uvs is not None:
                obj["uvs"] = _list(mesh.uvs)
        objects.append({**obj, "name": mesh.name} if mesh.name else obj)
    for s in scene.spheres:
        objects.append({"type": "sphere", "name": s.name, "center": _list(s.center),
                        "radius": s.radius, "material": names[s.material]})
    for p in scene.planes:
        objects.append({"type": "plane", "name": p.name, "point": _list(p.point),
                        "normal": _list(p.normal), "material": names[p.material]})
    return {
        "format": FORMAT, "version": VERSION,
        "camera": _camera_doc(scene.camera),
        "world": {"color": _list(scene.world.color)},
        "materials": {names[i]: _material_doc(m, f"material {names[i]!r}")
                      for i, m in enumerate(scene.materials)},
        "objects": objects,
        "lights": [_light_doc(light) for light in scene.lights],
    }


def save_scene(scene: Scene, path) -> Path:
    path = Path(path)
    path.write_text(json.dumps(scene_document(scene), indent=1) + "\n")
    return path

"""Scene files: versioned JSON, defined by core/io/scene.schema.json (docs/scene-format.md).

Loading checks the whole document against the schema and reports every error with its
path, then builds the scene through the Python API, which checks what a schema cannot
(indices in range, a camera frame that exists) and reports every bad part.
"""
from __future__ import annotations

import json
import math
import os
import re
import unicodedata
import warnings
from pathlib import Path

import numpy as np

from .. import files
from ..checks import is_whole, short, type_phrase
from ..errors import SceneError, SceneWarning
from ..limits import MAX_REPORTED_ERRORS, MAX_SCENE_FILE_BYTES
from ..nodes import ShaderProgram
from ..scene.camera import Camera
from ..scene.environment import EnvironmentTexture
from ..scene.generators import GENERATORS, check_generated_total
from ..scene.image import TextureUnusable
from ..scene.lights import AreaLight, PointLight, SpotLight, SunLight
from ..scene.material import CheckerTexture, ImageTexture, Material
from ..scene.motion import Motion
from ..scene.scene import WORLD_VISIBILITY, Scene, World
from ..scene.sun_disc import SunDisc
from ..scene.volume import Volume
from .pathcheck import file_kind, name_problem, os_phrase
from .paths import confined
from .schema import (
    labelled_path,
    nesting_error,
    number_errors,
    printable,
    schema,
    schema_errors,
)

FORMAT = "whitted-scene"
VERSION = 1

LIGHTS = {"point": PointLight, "spot": SpotLight, "sun": SunLight, "area": AreaLight}
MISSING_TEXTURE = (1.0, 0.0, 1.0)
RENDER_KEYS = frozenset(schema()["$defs"]["render"]["properties"])


def _light_keys(kind: str) -> list[str]:
    """What `save_scene` writes for a light: its schema's keys (the schema defines them)."""
    return sorted(k for k in schema()["$defs"][f"{kind}_light"]["properties"] if k != "type")


def _reject_constant(name: str):
    raise SceneError(f"{name} is not a number JSON allows; write a finite number")


class _Repeated(dict):
    """A JSON object that gave a key more than once (json keeps the last value silently)."""
    repeated: list


class _Objects:
    """json's object_pairs_hook: each object as a dict, marking those with a key given twice,
    so that the file can be refused naming where (_repeated_keys)."""

    def __init__(self):
        self.repeated = False

    def __call__(self, pairs: list) -> dict:
        obj = dict(pairs)
        if len(obj) == len(pairs):
            return obj
        self.repeated = True
        marked = _Repeated(obj)
        keys = [k for k, _ in pairs]
        marked.repeated = [k for k in obj if keys.count(k) > 1]
        return marked


def _repeated_keys(doc) -> list[str]:
    """Every key given twice in one object, with its path (iterative: any depth)."""
    out, stack = [], [((), doc)]
    while stack:
        path, node = stack.pop()
        if isinstance(node, _Repeated):
            where = labelled_path(doc, path)
            out += [f"{where}: key {short(k)} is given more than once; keep one (JSON readers "
                    f"differ on which one counts)" for k in node.repeated]
        items = (node.items() if isinstance(node, dict)
                 else enumerate(node) if isinstance(node, list) else ())
        stack.extend(((*path, k), v) for k, v in reversed(list(items))
                     if isinstance(v, (dict, list)))
    return out or ["a key is given more than once in one object; keep one"]


# The last key before a position: the field a syntax error is in.
_KEY_BEFORE = re.compile(r'"((?:[^"\\]|\\.){1,80})"\s*:[^:]*$')


def _syntax_error(path: Path, exc: json.JSONDecodeError) -> SceneError:
    """Where the JSON breaks, the key it breaks in, and what to write instead when the
    character there is a digit that is not 0-9 (JSON numbers are ASCII)."""
    doc, pos = exc.doc, exc.pos
    key = _KEY_BEFORE.search(doc[max(0, pos - 200):pos])
    near = f", in the value of '{printable(key[1])}'" if key else ""
    hint = ""
    if pos < len(doc) and not doc[pos].isascii():
        char = doc[pos]
        name = unicodedata.name(char, f"U+{ord(char):04X}")
        if char.isdigit() or char.isnumeric():
            hint = (f"; '{printable(char)}' ({name}) is not a digit JSON reads: write "
                    f"numbers with the digits 0-9")
        else:
            hint = f"; found '{printable(char)}' ({name})"
    return SceneError(f"{printable(path)}: not valid JSON (line {exc.lineno}, column "
                      f"{exc.colno}{near}: {exc.msg}{hint})")


class _Loader:
    def __init__(self, path: Path, allow_outside: bool = False):
        self.path, self.allow_outside = path, allow_outside
        self.base = path.parent
        self.problems: list[str] = []
        self.images: dict = {}          # decoded textures, by file (decoded)

    def where(self, *parts) -> str:
        return f"{printable(self.path.name)}: " + "".join(parts)

    def fail(self, problems: list[str]):
        shown = problems[:MAX_REPORTED_ERRORS]
        if len(problems) == 1:
            return SceneError(self.where(problems[0]))
        more = len(problems) - len(shown)
        lines = [f"{len(problems)} errors:", *(f"  {p}" for p in shown)]
        if more:
            lines.append(f"  ... and {more} more")
        return SceneError(self.where("\n".join(lines)))

    # -- reading and checking ----------------------------------------------------------------
    def document(self) -> dict:
        doc = self.parse(self.read())
        if not isinstance(doc, dict):
            raise SceneError(self.where(f"top level: {type_phrase(doc, 'object')}"))
        if self.objects.repeated:
            raise self.fail(_repeated_keys(doc))
        if doc.get("format") != FORMAT:
            raise SceneError(self.where(f"format must be {FORMAT!r}, got "
                                        f"{short(doc.get('format'))}"))
        if doc.get("version") != VERSION or not is_whole(doc["version"]):
            raise SceneError(self.where(f"version {short(doc.get('version'))} is not "
                                        f"supported; this build reads version {VERSION}"))
        problems = schema_errors(doc) + number_errors(doc)
        if problems:
            raise self.fail(problems)
        return doc

    def read(self) -> bytes:
        """The file's bytes, bounded by what is read (a FIFO, a device or a growing file
        says nothing true in st_size) and opened without blocking (a FIFO would wait
        forever for a writer)."""
        shown = printable(self.path)
        problem = name_problem(str(self.path))
        if problem:
            raise SceneError(f"{shown}: {problem}")
        try:
            raw = files.read_regular(self.path, MAX_SCENE_FILE_BYTES)
        except files.NotRegularFile as exc:
            raise SceneError(f"{shown}: is {file_kind(exc.mode)}, not a regular file; give "
                             f"the scene file (.json) itself") from None
        except files.TooLarge:
            raise SceneError(f"{shown}: more than {MAX_SCENE_FILE_BYTES:,} bytes; a scene "
                             f"file may hold at most that (generate large meshes "
                             f"instead)") from None
        except OSError as exc:
            raise SceneError(f"{shown}: cannot be read ({os_phrase(exc)})") from None
        deep = nesting_error(raw)
        if deep:
            raise SceneError(self.where(deep))
        return raw

    def parse(self, raw: bytes):
        """The JSON, its objects marked where a key is repeated (self.objects)."""
        self.objects = _Objects()
        try:
            return json.loads(raw, parse_constant=_reject_constant,
                              object_pairs_hook=self.objects)
        except json.JSONDecodeError as exc:
            raise _syntax_error(self.path, exc) from None
        except UnicodeDecodeError as exc:
            raise SceneError(f"{printable(self.path)}: not valid JSON (byte {exc.start:,} is "
                             f"not UTF-8 text; save the file as UTF-8)") from None
        except SceneError as exc:
            raise SceneError(self.where(str(exc))) from None
        except ValueError as exc:     # Python reads whole numbers of up to 4,300 digits
            if "digits" not in str(exc):
                raise
            raise SceneError(self.where("a number has thousands of digits, more than any "
                                        "value a scene takes; write large numbers with an "
                                        "exponent (1e30)")) from None

    def load(self) -> tuple[Scene, dict]:
        doc = self.document()
        try:
            check_generated_total(doc.get("objects", []))
        except SceneError as exc:
            raise SceneError(self.where(f"objects: {exc}")) from None
        scene = Scene()
        names = self.materials(scene, doc.get("materials", {}))
        for i, obj in enumerate(doc.get("objects", [])):
            self.attempt(f"objects[{i}] ({obj['type']})", self.object, scene, obj, names)
        meshes = [obj for obj in doc.get("objects", []) if obj["type"] in ("mesh", "generated")]
        if not self.problems:      # instances refer to meshes by place: all must be there
            for i, spec in enumerate(doc.get("instances", [])):
                self.attempt("", self.instance, scene, spec, names, meshes, i)
        for i, spec in enumerate(doc.get("lights", [])):
            self.attempt(f"lights[{i}] ({spec['type']})", self.light, scene, spec)
        scene.camera = self.attempt("", self.camera, doc["camera"])
        scene.world = self.attempt("", self.world, doc.get("world", {}))
        if "motion" in doc:
            scene.motion = self.attempt("", self.motion, doc["motion"])
        if not self.problems:
            self.attempt("", scene.validate)
        if self.problems:
            raise self.fail(self.problems)
        return scene, doc.get("render", {})

    def attempt(self, where: str, build, *args):
        """build(*args), or None with its SceneError noted: every bad part is reported."""
        try:
            return build(*args)
        except SceneError as exc:
            self.problems.append(f"{where}: {exc}" if where else str(exc))
            return None

    # -- building (the document is valid: only what a schema cannot say is checked here) -----
    def materials(self, scene: Scene, specs: dict) -> dict:
        names = {}
        for name, spec in specs.items():
            where = f"materials.{printable(name)}"
            spec = dict(spec)
            if "texture" in spec:       # if it fails, it is noted and the material kept
                spec["texture"] = self.attempt(f"{where}.texture", self.texture,
                                               spec["texture"], f"{where}.texture")
            if "volume" in spec:
                spec["volume"] = self.attempt(f"{where}.volume", lambda: Volume(**spec["volume"]))
            material = self.attempt("", lambda: Material(**spec, name=name))
            if material is not None:
                names[name] = scene.add_material(material)
        return names

    def texture(self, spec: dict, where: str):
        args = {k: v for k, v in spec.items() if k != "type"}
        if spec["type"] == "checker":
            return CheckerTexture(**args)
        _check_file_name(spec["path"])
        path = confined(self.base, spec["path"], "path", self.allow_outside)
        try:
            image, caught = self.decoded(path, spec.get("colorspace", "sRGB"))
        except TextureUnusable as exc:
            # Render on with Blender's stand-in for a missing image: loud magenta.
            warnings.warn(self.where(f"{where}: {exc}; magenta is used instead"),
                          SceneWarning, stacklevel=2)
            return CheckerTexture(color1=MISSING_TEXTURE, color2=MISSING_TEXTURE)
        for w in caught:        # what the image said (negative pixels), with its field
            message = (self.where(f"{where}: {w.message}") if issubclass(w.category, SceneWarning)
                       else w.message)
            warnings.warn(message, w.category, stacklevel=2)
        return image

    def decoded(self, path: Path, colorspace: str) -> tuple[ImageTexture, list]:
        """The texture and the warnings its decoding gave, decoded once per file and colour
        space however many materials use it (40 materials of one 8192² texture were 40
        decodes, 32 GB). A file is known by its device, inode, size and time of change."""
        try:
            st = os.stat(path)
            key = (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns, colorspace)
        except (OSError, ValueError):
            key = None                  # the reader says what is wrong with it
        if key in self.images:
            return self.images[key]
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", SceneWarning)
            image = ImageTexture.from_file(str(path), colorspace)
        if key is not None:
            self.images[key] = image, caught
        return image, caught

    def world(self, spec: dict) -> World:
        args = dict(spec)
        if "texture" in args:
            tex = dict(args["texture"])
            image = self.texture({"type": "image", "path": tex.pop("path"),
                                  "colorspace": tex.pop("colorspace", "sRGB")},
                                 "world.texture")
            if not isinstance(image, ImageTexture):     # missing: magenta, as for materials
                image = ImageTexture(pixels=np.reshape(MISSING_TEXTURE, (1, 1, 3)))
            args["texture"] = EnvironmentTexture(image, **tex)
        if "volume" in args:
            args["volume"] = Volume(**args["volume"])
        if "sun_disc" in args:
            args["sun_disc"] = SunDisc(**args["sun_disc"])
        return World(**args)

    def material_ref(self, name, names: dict):
        if name is None:
            return None
        if name not in names:
            raise SceneError(f"material {name!r} is not defined; defined: "
                             f"{', '.join(map(printable, names)) or 'none'}")
        return names[name]

    def object(self, scene: Scene, obj: dict, names: dict) -> None:
        kind, name = obj["type"], obj.get("name", "")
        material = self.material_ref(obj.get("material"), names)
        index = obj.get("pass_index", 0)
        if kind == "sphere":
            scene.add_sphere(obj["center"], obj["radius"], material, name=name,
                             pass_index=index)
        elif kind == "plane":
            scene.add_plane(obj["point"], obj["normal"], material, name=name,
                            pass_index=index)
        elif kind == "mesh":
            self.mesh(scene, obj, "", names, name)
        else:
            gen, params = obj["generator"], obj.get("params", {})
            verts, tris, normals, uvs = GENERATORS[gen](**params)
            mesh = scene.add_mesh(verts, tris, material, normals=normals, uvs=uvs, name=name)
            scene.meshes[mesh].source = {"generator": gen, "params": params}

    def mesh(self, scene: Scene, obj: dict, where: str, names: dict, name: str) -> None:
        """A hook: core/io/bundle.py's loader fills the arrays in from its .npz first."""
        material = (self.palette(obj, names) if "material_indices" in obj
                    else self.material_ref(obj.get("material"), names))
        scene.add_mesh(obj["vertices"], obj["triangles"], material,
                       normals=obj.get("normals"), uvs=obj.get("uvs"), name=name,
                       pass_index=obj.get("pass_index", 0),
                       uv_mask=obj.get("uv_mask"))     # only a bundle's arrays hold one

    def palette(self, obj: dict, names: dict) -> np.ndarray:
        palette = [self.material_ref(n, names) for n in obj.get("materials", [])]
        idx = obj["material_indices"]
        # Compared before any cast: 2**63 does not fit int64 (and a cast would wrap it).
        over = (np.flatnonzero(np.asarray(idx) >= len(palette)) if isinstance(idx, np.ndarray)
                else [i for i, k in enumerate(idx) if k >= len(palette)])
        if len(over):
            i = int(over[0])
            raise SceneError(f"material_indices[{i}] = {idx[i]} refers outside materials "
                             f"(0..{len(palette) - 1})")
        return np.asarray(palette, dtype=np.int64)[np.asarray(idx, dtype=np.int64)]

    def instance(self, scene: Scene, spec: dict, names: dict, meshes: list, i: int) -> None:
        mesh = spec["mesh"]
        if isinstance(mesh, int) and mesh >= len(meshes):
            raise SceneError(f"instances[{i}].mesh: {mesh} is not one of the file's "
                             f"{len(meshes)} mesh and generated objects")
        materials = spec.get("materials")
        if materials is not None:
            materials = np.array([self.material_ref(n, names) for n in materials], np.int64)
        scene.add_instance(mesh, spec["matrix"], materials, random=spec.get("random", 0.0),
                           color=spec.get("color"), pass_index=spec.get("pass_index", 0),
                           name=spec.get("name", ""), label=i)

    def motion(self, spec: dict) -> Motion:
        instances = {}
        for i, entry in enumerate(spec.get("instances", [])):
            if entry["instance"] in instances:
                raise SceneError(f"motion: instances[{i}]: instance {entry['instance']} "
                                 f"is given twice")
            instances[entry["instance"]] = entry["matrices"]
        meshes, normals = {}, {}
        for i, entry in enumerate(spec.get("meshes", [])):
            if entry["mesh"] in meshes:
                raise SceneError(f"motion: meshes[{i}]: mesh {entry['mesh']} is given twice")
            meshes[entry["mesh"]] = entry["vertices"]
            if "normals" in entry:
                normals[entry["mesh"]] = entry["normals"]
        return Motion(times=spec["times"], camera=spec.get("camera"), instances=instances,
                      curve=spec.get("curve"), meshes=meshes, mesh_normals=normals)

    def light(self, scene: Scene, spec: dict) -> None:
        args = {k: v for k, v in spec.items() if k != "type"}
        if spec["type"] == "spot" and "spot_size" in args:
            args["spot_size"] = math.radians(args["spot_size"])   # degrees in files
        scene.add_light(LIGHTS[spec["type"]](**args))

    def camera(self, spec: dict) -> Camera:
        args = dict(spec)
        if args.get("clip_end") is None:
            args.pop("clip_end", None)
        if "target" in args or "eye" in args:
            if "position" in args or "forward" in args:
                raise SceneError("camera: give either eye/target or position/forward, not both")
            return Camera.look_at(args.pop("eye", (0, -8, 3)), args.pop("target", (0, 0, 0)),
                                  **args)
        return Camera(**args)


def _check_file_name(name: str) -> None:
    """A texture's file name must be one the file system can be asked for: a JSON escape
    can spell a lone surrogate ("\\ud800.png"), which no file name encodes."""
    try:
        os.fsencode(name)
    except UnicodeEncodeError as exc:
        raise SceneError(f"path: {name!r} cannot be a file name (character "
                         f"{exc.start + 1} is a lone UTF-16 surrogate); write the name in "
                         f"plain UTF-8") from None


def load_scene_with_settings(path, *, allow_outside: bool = False) -> tuple[Scene, dict]:
    """The scene and the file's "render" defaults (a dict of RenderSettings fields).

    Texture paths must stay inside the scene file's folder unless allow_outside."""
    return _Loader(Path(path), allow_outside).load()


def load_scene(path, *, allow_outside: bool = False) -> Scene:
    return load_scene_with_settings(path, allow_outside=allow_outside)[0]


# -- writing ---------------------------------------------------------------------------------
def _list(a) -> list:
    return np.asarray(a).tolist()


def _texture_path(path: str, base: Path | None) -> str:
    """Relative to the scene file's folder where it lies inside it (what loading allows)."""
    path = Path(path).resolve()
    if base is not None and base.resolve() in path.parents:
        return path.relative_to(base.resolve()).as_posix()
    return str(path)


def _material_doc(m: Material, where: str, base: Path | None) -> dict:
    doc = {k: _list(getattr(m, k)) for k in ("diffuse", "specular", "reflect", "transmit",
                                              "emission")}
    doc.update(shininess=m.shininess, ior=m.ior)
    if m.roughness > 0:
        doc["roughness"] = m.roughness
    if m.multiscatter is not None:
        doc["multiscatter"] = _list(m.multiscatter)
    if np.any(m.fresnel_reflect > 0):
        doc["fresnel_reflect"] = _list(m.fresnel_reflect)
    if m.ambient is not None:
        doc["ambient"] = _list(m.ambient)
    if m.volume is not None:
        doc["volume"] = _volume_doc(m.volume)
    if not m.surface:
        doc["surface"] = False
    if m.pass_index:
        doc["pass_index"] = m.pass_index
    if m.normal is not None:       # its programs have no JSON form, as textures' have not
        raise SceneError(f"{where}: a normal map or bump cannot be saved in a scene file "
                         f"yet; render it from Blender")
    if isinstance(m.texture, CheckerTexture):
        doc["texture"] = {"type": "checker", "color1": _list(m.texture.color1),
                          "color2": _list(m.texture.color2), "scale": m.texture.scale}
    elif isinstance(m.texture, ShaderProgram):
        raise SceneError(f"{where}: a shader node program cannot be saved in a scene file "
                         f"yet; render it from Blender")
    elif isinstance(m.texture, ImageTexture):
        if not m.texture.path:
            raise SceneError(f"{where}: an image texture made from pixels, not a file, cannot be "
                             f"saved; use ImageTexture.from_file")
        doc["texture"] = {"type": "image", "path": _texture_path(m.texture.path, base),
                          "colorspace": m.texture.colorspace}
    return doc


def _volume_doc(v: Volume) -> dict:
    return {"absorption": _list(v.absorption), "scattering": _list(v.scattering),
            "emission": _list(v.emission), "anisotropy": v.anisotropy}


def _light_doc(light) -> dict:
    kind = {PointLight: "point", SpotLight: "spot", SunLight: "sun", AreaLight: "area"}[type(light)]
    doc = {"type": kind}
    for key in _light_keys(kind):
        value = getattr(light, key)
        doc[key] = _list(value) if isinstance(value, np.ndarray) else value
    if kind == "spot":
        doc["spot_size"] = math.degrees(light.spot_size)
    return doc


def _camera_doc(cam: Camera) -> dict:
    doc = {k: _list(getattr(cam, k)) for k in ("position", "forward", "up")}
    for k in ("fov_y", "width", "height", "projection", "ortho_height", "shift_x", "shift_y",
              "clip_start", "aperture_radius", "focus_distance", "aperture_blades",
              "aperture_rotation"):
        doc[k] = getattr(cam, k)
    doc["clip_end"] = None if math.isinf(cam.clip_end) else cam.clip_end
    return doc


def _world_doc(world: World, base: Path | None) -> dict:
    doc = {"color": _list(world.color)}
    if world.lighting != "ambient":
        doc["lighting"] = world.lighting
    for name in WORLD_VISIBILITY:
        if not getattr(world, name):
            doc[name] = False
    if world.volume is not None:
        doc["volume"] = _volume_doc(world.volume)
    if world.sun_disc is not None:
        doc["sun_disc"] = world.sun_disc.document()
    defaults = World()
    for name in ("mist_start", "mist_depth", "mist_falloff", "ao_distance"):
        if getattr(world, name) != getattr(defaults, name):   # only the Mist and AO passes'
            doc[name] = getattr(world, name)
    env = world.texture
    if env is not None:
        if not env.image.path:
            raise SceneError("world: an environment image made from pixels, not a file, cannot "
                             "be saved; use ImageTexture.from_file")
        doc["texture"] = {"path": _texture_path(env.image.path, base),
                          "colorspace": env.image.colorspace, "strength": env.strength,
                          "matrix": _list(env.matrix), "offset": _list(env.offset)}
    return doc


def scene_document(scene: Scene, base: Path | None = None) -> dict:
    """The scene as a document; texture paths relative to `base` (the file's folder)."""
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
            if mesh.pass_index is not None:
                one = np.unique(mesh.pass_index)
                obj["pass_index"] = int(one[0]) if len(one) == 1 else _list(mesh.pass_index)
        objects.append({**obj, "name": mesh.name} if mesh.name else obj)
    index = lambda shape: {"pass_index": shape.pass_index} if shape.pass_index else {}
    for s in scene.spheres:
        objects.append({"type": "sphere", "name": s.name, "center": _list(s.center),
                        "radius": s.radius, "material": names[s.material], **index(s)})
    for p in scene.planes:
        objects.append({"type": "plane", "name": p.name, "point": _list(p.point),
                        "normal": _list(p.normal), "material": names[p.material],
                        **index(p)})
    doc = {
        "format": FORMAT, "version": VERSION,
        "camera": _camera_doc(scene.camera),
        "world": _world_doc(scene.world, base),
        "materials": {names[i]: _material_doc(m, f"material {names[i]!r}", base)
                      for i, m in enumerate(scene.materials)},
        "objects": objects,
        "lights": [_light_doc(light) for light in scene.lights],
    }
    if scene.instances:
        doc["instances"] = _instances_doc(scene, names)
    if scene.motion is not None:
        doc["motion"] = _motion_doc(scene.motion)
    return doc


def _motion_doc(motion: Motion) -> dict:
    doc = {"times": _list(motion.times)}
    if motion.curve is not None:
        doc["curve"] = _list(motion.curve)
    if motion.camera is not None:
        doc["camera"] = _list(motion.camera)
    if motion.instances:
        doc["instances"] = [{"instance": k, "matrices": _list(m)}
                            for k, m in sorted(motion.instances.items())]
    if motion.meshes:
        doc["meshes"] = [dict({"mesh": k, "vertices": _list(v)},
                              **({"normals": _list(motion.mesh_normals[k])}
                                 if k in motion.mesh_normals else {}))
                         for k, v in sorted(motion.meshes.items())]
    return doc


def _instances_doc(scene: Scene, names: list) -> list:
    """Instances by mesh index: the meshes come first among the objects, in order."""
    cols = scene.instances.columns
    out = []
    for k in range(len(cols)):
        entry = {"mesh": int(cols.mesh[k]), "matrix": _list(cols.matrix[k]),
                 "random": float(cols.random[k]), "color": _list(cols.color[k]),
                 "pass_index": int(cols.pass_index[k])}
        table = cols.materials_of(k)
        if table is not None:
            entry["materials"] = [names[i] for i in table]
        if cols.names[k]:
            entry["name"] = cols.names[k]
        out.append(entry)
    return out


def save_scene(scene: Scene, path) -> Path:
    path = Path(path)
    path.write_text(json.dumps(scene_document(scene, path.parent), indent=1) + "\n")
    return path

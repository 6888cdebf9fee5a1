"""A bundle's manifest (bundle.json), read as untrusted input.

A bundle may come from anyone (a farm's shared folder, bytes sent to a worker), so its
manifest is checked against bundle.schema.json, with every error reported at once and
worded as scene files' are: member names are plain names inside the bundle folder (no
'..', no absolute path), each size is bounded here and later checked against the file
before it is read. jsonschema is imported only when a manifest is checked: the Blender
add-on writes bundles and never needs it.
"""
from __future__ import annotations

import json
import re
from functools import lru_cache
from pathlib import Path

from ..checks import is_whole, short
from ..errors import SceneError
from ..limits import MAX_REPORTED_ERRORS, MAX_SCENE_FILE_BYTES
from ..scene.image import MAX_TEXTURE_FILE_BYTES
from . import schema as scene_schema
from .schema import strict_validator

FORMAT = "whitted-bundle"
VERSION = 1
MANIFEST, SCENE, ARRAYS, TEXTURES = "bundle.json", "scene.json", "arrays.npz", "textures"
SCHEMA_PATH = Path(__file__).with_name("bundle.schema.json")

# Limits on what one bundle may ask for (bundle.schema.json states the same numbers).
MAX_MANIFEST_BYTES = 4 * 2**20          # 10,000 entries of ~130 bytes
MAX_BUNDLE_FILES = 10_000
# The meshes' arrays: ~100 M triangles with normals and uvs. A zip member's size is
# checked before it is inflated, and the sum of all of them, against the same limit.
MAX_ARRAYS_BYTES = 4 * 2**30
MAX_ARRAYS_DIRECTORY_BYTES = 16 * 2**20  # the .npz's table of members, parsed whole by zipfile
MAX_FRAME = 1_048_574                   # Blender's MAXFRAME, either sign
MAX_TRIANGLES = 2**40
MEMBER_LIMITS = {SCENE: MAX_SCENE_FILE_BYTES, ARRAYS: MAX_ARRAYS_BYTES,
                 TEXTURES: MAX_TEXTURE_FILE_BYTES}
# A member: scene.json, arrays.npz or textures/<plain name>: no '..', no '/', no '\'.
MEMBER_NAME = re.compile(r"(scene\.json|arrays\.npz|textures/[A-Za-z0-9_-][A-Za-z0-9_.-]{0,127})")
MEMBER_HINT = (f"a member is {SCENE}, {ARRAYS} or {TEXTURES}/<name>: a plain name inside the "
               f"bundle folder, with no '..', absolute path or further folder")


def member_limit(name: str) -> int:
    return MEMBER_LIMITS[name.split("/")[0]]


def schema() -> dict:
    return json.loads(SCHEMA_PATH.read_text())


def parse(raw: bytes, where: str) -> dict:
    """The manifest in `raw` (bundle.json's bytes); SceneError with every problem."""
    doc = _json(raw, where)
    if not isinstance(doc, dict):
        raise SceneError(f"{where}: top level: {short(doc)} is not of type 'object'")
    if doc.get("format") != FORMAT or doc.get("version") != VERSION or not is_whole(
            doc.get("version")):
        raise SceneError(f"{where}: format {short(doc.get('format'))} version "
                         f"{short(doc.get('version'))} is not a {FORMAT} version {VERSION}; "
                         f"export the bundle again with this version")
    problems = errors(doc)
    if problems:
        raise many(where, problems, "export the bundle again or copy the whole folder")
    return doc


def many(where: str, problems: list[str], fix: str) -> SceneError:
    """One SceneError for all of `problems`: one line for one, a list for more."""
    if len(problems) == 1:
        return SceneError(f"{where}: {problems[0]}; {fix}")
    shown = problems[:MAX_REPORTED_ERRORS]
    lines = [f"{where}: {len(problems)} errors ({fix}):", *(f"  {p}" for p in shown)]
    if len(problems) > len(shown):
        lines.append(f"  ... and {len(problems) - len(shown)} more")
    return SceneError("\n".join(lines))


def _json(raw: bytes, where: str):
    def reject_constant(name):
        raise SceneError(f"{name} is not a number JSON allows")

    def no_duplicates(pairs):
        keys = [k for k, _ in pairs]
        if len(set(keys)) != len(keys):
            twice = next(k for k in keys if keys.count(k) > 1)
            raise SceneError(f"key {short(twice)} is given twice")
        return dict(pairs)

    try:
        return json.loads(raw, parse_constant=reject_constant, object_pairs_hook=no_duplicates)
    except SceneError as exc:
        raise SceneError(f"{where}: {exc}") from None
    except RecursionError:
        raise SceneError(f"{where}: nested too deep to be a manifest") from None
    except ValueError as exc:       # JSONDecodeError, not UTF-8, an integer of 5,000 digits
        raise SceneError(f"{where}: not valid JSON ({str(exc)[:120]})") from None


# -- the schema ------------------------------------------------------------------------------
@lru_cache(maxsize=1)
def _validator():
    return strict_validator(schema(), "scene bundles")     # the scene schema's strict types


def errors(doc: dict) -> list[str]:
    """Every way `doc` breaks bundle.schema.json, as 'path: what is wrong'."""
    found = sorted(_validator().iter_errors(doc), key=lambda e: [str(p) for p in e.absolute_path])
    return [f"{_label(e.absolute_path)}: {_phrase(e)}" for e in found]


def _label(parts) -> str:
    """('files', 'scene.json', 'bytes') -> "files['scene.json'].bytes"."""
    out = ""
    for p in parts:
        out += f".{p}" if (out and p in ("bytes", "sha256")) else (
            f"[{p!r}]" if out else str(p))
    return out or "top level"


def _phrase(error) -> str:
    if error.validator == "pattern" and "propertyNames" in error.relative_schema_path:
        return f"member {short(error.instance)} is not allowed: {MEMBER_HINT}"
    if error.validator == "maxProperties":
        return (f"lists {len(error.instance):,} files; a bundle holds at most "
                f"{error.validator_value:,}")
    if error.validator == "pattern":
        return f"{short(error.instance)} is not a SHA-256 in hex (64 of 0-9, a-f)"
    if error.validator == "maximum" and isinstance(error.instance, int) and \
            error.path and error.path[-1] == "bytes":
        return (f"{error.instance:,} bytes, more than the {error.validator_value:,} a bundle "
                f"member of this kind may hold")
    return scene_schema._phrase(error)     # the scene schema's words for the rest


# -- what an earlier save_bundle wrote -------------------------------------------------------
def previous_members(raw: bytes, where: str) -> set[str]:
    """The members an earlier save_bundle recorded in the manifest `raw`: what a new save
    into the same folder may replace or remove. Checked without jsonschema (Blender has
    none): a manifest of this format whose names are all plain member names; else
    SceneError, and nothing in the folder is touched."""
    try:
        doc = _json(raw, where)
    except SceneError as exc:
        raise SceneError(f"{exc}; it is not a manifest save_bundle wrote; give a new or empty "
                         f"folder") from None
    files = doc.get("files") if isinstance(doc, dict) else None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or not isinstance(files, dict):
        raise SceneError(f"{where}: is not a manifest save_bundle wrote; give a new or empty "
                         f"folder")
    bad = [name for name in files if not MEMBER_NAME.fullmatch(name)]
    if bad:
        raise SceneError(f"{where}: member {short(bad[0])} is not allowed ({MEMBER_HINT}); "
                         f"nothing was removed; give a new or empty folder")
    return set(files)

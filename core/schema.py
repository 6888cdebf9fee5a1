"""The scene schema (scene.schema.json): validation, and every error worded with its path.

jsonschema finds the errors; they are worded with core/checks.py's phrases so that a scene
file and the Python API describe the same mistake alike. jsonschema is imported only when
a file is checked: the Blender add-on builds scenes through the API and never needs it.
"""
from __future__ import annotations

import json
import re
from functools import lru_cache
from pathlib import Path

import numpy as np

from .checks import (float_phrase, is_real, is_whole, length_phrase, maximum_phrase,
                     minimum_phrase, short, type_phrase)
from .limits import MAX_JSON_NESTING

SCHEMA_PATH = Path(__file__).with_name("scene.schema.json")


def schema() -> dict:
    return json.loads(SCHEMA_PATH.read_text())


@lru_cache(maxsize=1)
def _validator():
    import jsonschema

    # Strict types: JSON Schema counts 3.0 as an integer; we do not convert it to 3.
    checker = jsonschema.Draft202012Validator.TYPE_CHECKER.redefine_many({
        "integer": lambda _, x: is_whole(x),
        "number": lambda _, x: is_real(x),
    })
    cls = jsonschema.validators.extend(jsonschema.Draft202012Validator, type_checker=checker)
    return cls(schema())


def _labelled_path(doc, parts) -> str:
    """('lights', 2, 'spot_size') -> 'lights[2] (spot).spot_size': the path, with the
    kind of each typed object on it."""
    out, node = "", doc
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
        node = node[p]
        if isinstance(p, int) and isinstance(node, dict) and isinstance(node.get("type"), str):
            out += f" ({node['type'][:20]})"
    return out or "top level"


def _phrase(error) -> str:
    """The error in checks.py's words where it has one, else jsonschema's."""
    kind, value, rule, sch = error.validator, error.instance, error.validator_value, error.schema
    if kind == "type":
        return type_phrase(value, *([rule] if isinstance(rule, str) else rule))
    if kind in ("minimum", "exclusiveMinimum"):
        return minimum_phrase(value, rule, kind == "exclusiveMinimum")
    if kind in ("maximum", "exclusiveMaximum"):
        return maximum_phrase(value, rule, kind == "exclusiveMaximum")
    if kind in ("minItems", "maxItems") and sch.get("minItems") == sch.get("maxItems"):
        return length_phrase(sch["minItems"], len(value))
    if kind == "additionalProperties":
        allowed = sorted(sch.get("properties", {}))
        unknown = sorted(set(value) - set(allowed))
        return (f"unknown key {short(unknown[0], 40)}; expected one of {', '.join(allowed)}")
    if kind == "required":
        missing = [k for k in rule if k not in value]
        return f"missing key {missing[0]!r}"
    if kind in ("enum", "const"):
        options = rule if kind == "enum" else [rule]
        return f"must be one of {', '.join(repr(o) for o in options)}, got {short(value)}"
    return error.message if len(error.message) < 200 else error.message[:200] + " ..."


def schema_errors(doc) -> list[str]:
    """Every way `doc` breaks the schema, as 'path: what is wrong', in document order."""
    errors = sorted(_validator().iter_errors(doc), key=lambda e: list(map(str, e.absolute_path)))
    out = []
    for e in errors:
        if e.validator in ("allOf", "if", "then"):
            continue
        out.append(f"{_labelled_path(doc, e.absolute_path)}: {_phrase(e)}")
    return out


def number_errors(doc) -> list[str]:
    """Numbers that float64 or float32 cannot hold (1e400, 10**400, 1e39), with their path.

    Iterative, so a deep document cannot exhaust the stack; the schema's type checks have
    already refused strings and booleans."""
    out, stack = [], [((), doc)]
    while stack:
        path, node = stack.pop()
        if isinstance(node, dict):
            stack.extend(((*path, k), v) for k, v in reversed(list(node.items())))
        elif isinstance(node, list):
            if node and all(type(x) is float for x in node):       # the common case, fast
                arr = np.asarray(node)
                if np.all(np.abs(arr) <= np.finfo(np.float32).max):
                    continue
            stack.extend(((*path, i), v) for i, v in reversed(list(enumerate(node))))
        elif is_real(node):
            problem = float_phrase(node)
            if problem:
                out.append(f"{_labelled_path(doc, path)}: {problem}")
    return out


_STRING = re.compile(rb'"(?:[^"\\]|\\.)*"')


def nesting_depth(text: bytes) -> int:
    """How deep [ and { nest, counted without parsing (strings are skipped)."""
    stripped = np.frombuffer(_STRING.sub(b'""', text), dtype=np.uint8)
    step = (np.isin(stripped, (ord("["), ord("{"))).astype(np.int32)
            - np.isin(stripped, (ord("]"), ord("}"))).astype(np.int32))
    return int(np.cumsum(step).max(initial=0))


def nesting_error(text: bytes) -> str | None:
    depth = nesting_depth(text)
    if depth > MAX_JSON_NESTING:
        return (f"nested {depth} deep; a scene file nests at most {MAX_JSON_NESTING} deep "
                f"(a valid one, 5)")
    return None

"""The scene schema (scene.schema.json): validation, and every error worded with its path.

jsonschema finds the errors; they are worded with core/checks.py's phrases so that a scene
file and the Python API describe the same mistake alike. jsonschema is imported only when
a file is checked: the Blender add-on builds scenes through the API and never needs it.
"""
from __future__ import annotations

import json
import re
from functools import lru_cache
from itertools import chain
from pathlib import Path

import numpy as np

from ..checks import (
    float_phrase,
    is_real,
    is_whole,
    length_phrase,
    maximum_phrase,
    minimum_phrase,
    short,
    type_phrase,
)
from ..errors import SceneError
from ..limits import FLOAT32_MAX, MAX_JSON_NESTING

SCHEMA_PATH = Path(__file__).with_name("scene.schema.json")


def schema() -> dict:
    return json.loads(SCHEMA_PATH.read_text())


def strict_validator(schema_doc: dict, reading: str):
    """A Draft 2020-12 validator of `schema_doc` with strict types: JSON Schema counts 3.0
    as an integer and True as a number; we do not convert them. `reading` says what needs
    jsonschema, should it be missing."""
    try:
        import jsonschema
    except ImportError:
        raise SceneError(f"reading {reading} needs the jsonschema package "
                         "(requirements.txt)") from None
    checker = jsonschema.Draft202012Validator.TYPE_CHECKER.redefine_many({
        "integer": lambda _, x: is_whole(x),
        "number": lambda _, x: is_real(x),
    })
    cls = jsonschema.validators.extend(jsonschema.Draft202012Validator, type_checker=checker)
    return cls(schema_doc)


@lru_cache(maxsize=1)
def _validator():
    return strict_validator(schema(), "scene files")


def printable(text) -> str:
    """`text` as it may reach a terminal: each character that does not print (control
    characters, the ESC of an ANSI sequence, line breaks, bidirectional overrides, lone
    surrogates) written as its escape, \\x1b or \\n, as repr writes it; the rest as is,
    so that ordinary names read as they are. A name from a file can then neither clear
    the screen nor start a line of its own that looks like one of ours."""
    text = str(text)
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def labelled_path(doc, parts) -> str:
    """('lights', 2, 'spot_size') -> 'lights[2] (spot).spot_size': the path, with the
    kind of each typed object on it; names in it escaped (printable)."""
    out, node = "", doc
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{printable(p)}" if out else printable(p))
        node = node[p]
        if isinstance(p, int) and isinstance(node, dict) and isinstance(node.get("type"), str):
            out += f" ({printable(node['type'][:20])})"
    return out or "top level"


def _phrase(error) -> str:
    """The error in checks.py's words where it has one, else jsonschema's."""
    kind, value, rule, sch = error.validator, error.instance, error.validator_value, error.schema
    if kind == "type":
        types = [rule] if isinstance(rule, str) else rule
        phrase = type_phrase(value, *types)
        if isinstance(value, str) and {"number", "integer"} & set(types) and (
                set(types) <= {"number", "integer"} or _looks_like_number(value)):
            return f"{phrase}; {_number_fix(value)}"
        return phrase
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


_JSON_NUMBER = re.compile(r"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?")


def _looks_like_number(value: str) -> bool:
    try:
        float(value)          # "4", "٤", "1_0", " 4 " (what a quiet conversion would take)
    except ValueError:
        return False
    return True


def _number_fix(value: str) -> str:
    """What to write for a number given as a string ("4", "٤", "1_0"), which is refused,
    never converted (Python's float() would read all three)."""
    plain = value.strip()
    if _JSON_NUMBER.fullmatch(plain):
        return f"write {plain} without the quotes"
    return "write a number without quotes, in the digits 0-9 (e.g. 4, 0.5 or 1e-3)"


# -- long arrays -------------------------------------------------------------------------------
# jsonschema spends ~100 µs on each number: 30 s for a 65,000-triangle mesh. A long array
# whose rows are alike (numbers, the same count per row) is checked through the rows that
# stand for it: the first row of each pattern of types, and the rows holding each column's
# minimum and maximum. If any row breaks the schema, one of those does; its error is
# reported at its own index, once for each kind of break rather than once for every row.
LONG = 16


def _representatives(node: list) -> list[int] | None:
    """Indices of the rows of `node` that stand for all of it, or None if not alike."""
    if len(node) <= LONG:
        return None
    rows = node if isinstance(node[0], list) else [[x] for x in node]
    width = len(rows[0])
    if _all_ints_or_all_floats(rows, width):     # the usual mesh array, checked in C
        numeric_rows = range(len(rows))
        return _with_extremes(rows, numeric_rows, {0})
    first_of_pattern, numeric_rows = {}, []
    for i, row in enumerate(rows):
        if type(row) is not list or len(row) != width:
            return None
        pattern = tuple(type(x) for x in row)
        if pattern not in first_of_pattern:
            if not all(t in (int, float, str, bool) for t in pattern):
                return None
            first_of_pattern[pattern] = i
        if all(t is int or t is float for t in pattern):
            numeric_rows.append(i)
    return _with_extremes(rows, numeric_rows, set(first_of_pattern.values()))


def _all_ints_or_all_floats(rows: list, width: int) -> bool:
    """Every row a list of `width` numbers, all of them int or all of them float (one type
    pattern): what the row-by-row walk below would find, at a tenth of its cost (it took
    1.1 s of a 76k-triangle scene file's 3.8 s load)."""
    if not all(type(row) is list and len(row) == width for row in rows):
        return False
    types = set(map(type, chain.from_iterable(rows)))
    return types == {float} or types == {int}


def _with_extremes(rows: list, numeric_rows, picks: set) -> list[int] | None:
    """`picks` and the numeric rows holding each column's minimum and maximum, sorted; None
    where a number does not fit a float or is not finite."""
    extremes = []
    if len(numeric_rows):
        try:
            values = np.asarray([rows[i] for i in numeric_rows], dtype=np.float64)
        except (OverflowError, ValueError):
            return None
        if not np.all(np.isfinite(values)):
            return None
        extremes = [numeric_rows[j] for j in (*np.argmin(values, axis=0).tolist(),
                                              *np.argmax(values, axis=0).tolist())]
    return sorted({*picks, *extremes})


def _reduced(node, path: tuple, cut: dict):
    """A copy of `node` with each long array of alike rows cut to its representatives,
    whose original indices go to cut[path]. (Recursive; nesting_error bounds the depth.)"""
    if isinstance(node, dict):
        return {k: _reduced(v, (*path, k), cut) for k, v in node.items()}
    if isinstance(node, list):
        picks = _representatives(node)
        if picks is not None:
            cut[path] = picks
            return [node[i] for i in picks]
        return [_reduced(v, (*path, i), cut) for i, v in enumerate(node)]
    return node


def _original_path(path: tuple, cut: dict) -> tuple:
    for prefix, picks in cut.items():
        n = len(prefix)
        if path[:n] == prefix and len(path) > n:
            return (*prefix, picks[path[n]], *path[n + 1:])
    return path


def schema_errors(doc) -> list[str]:
    """Every way `doc` breaks the schema, as 'path: what is wrong', in document order."""
    cut: dict = {}
    found = [(_original_path(tuple(e.absolute_path), cut), e)
             for e in _validator().iter_errors(_reduced(doc, (), cut))]
    out = []
    for path, e in sorted(found, key=lambda f: [(isinstance(p, str), p) for p in f[0]]):
        if e.validator in ("allOf", "if", "then"):
            continue
        out.append(f"{labelled_path(doc, path)}: {_phrase(e)}")
    return out


def _fits_float32(node: list) -> bool:
    try:
        values = np.asarray(node, dtype=np.float64)
    except (OverflowError, ValueError, TypeError):
        return False
    return bool(np.all(np.abs(values) <= FLOAT32_MAX))        # NaN and inf fail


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
            if _fits_float32(node):           # the common case: a whole array at once
                continue
            stack.extend(((*path, i), v) for i, v in reversed(list(enumerate(node))))
        elif is_real(node):
            problem = float_phrase(node)
            if problem:
                out.append(f"{labelled_path(doc, path)}: {problem}")
    return out


NESTING_BLOCK = 1 << 18         # bytes; the arrays of one block take ~20 bytes each


def nesting_depth(text: bytes) -> int:
    """How deep [ and { nest, counted without parsing (brackets inside strings are skipped).

    Read a block at a time, carrying what the next block needs (inside a string or not,
    the backslashes just before, the depth), so that the memory used is a few arrays of one
    block whatever the file holds (a regex over strings took ~125 bytes per character)."""
    deepest = depth = backslashes = 0
    inside = False
    view = memoryview(text)
    for start in range(0, len(text), NESTING_BLOCK):
        block = np.frombuffer(view[start:start + NESTING_BLOCK], dtype=np.uint8)
        n = len(block)
        at = np.arange(n)
        # The run of backslashes just before each byte: an odd run escapes a quote.
        last_other = np.maximum.accumulate(np.where(block != ord("\\"), at, -1 - backslashes))
        run_through = at - last_other
        run_before = np.concatenate(([backslashes], run_through[:-1]))
        quotes = (block == ord('"')) & (run_before % 2 == 0)
        quotes_so_far = np.cumsum(quotes) + inside
        outside = quotes_so_far % 2 == 0        # a bracket is never a quote
        opens = (block == ord("[")) | (block == ord("{"))
        closes = (block == ord("]")) | (block == ord("}"))
        step = (opens.astype(np.int64) - closes) * outside
        levels = depth + np.cumsum(step)
        deepest = max(deepest, int(levels.max(initial=depth)))
        depth, inside = int(levels[-1]), bool(quotes_so_far[-1] % 2)
        backslashes = int(run_through[-1])
    return deepest


def nesting_error(text: bytes) -> str | None:
    depth = nesting_depth(text)
    if depth > MAX_JSON_NESTING:
        return (f"nested {depth} deep; a scene file nests at most {MAX_JSON_NESTING} deep "
                f"(a valid one, 5)")
    return None

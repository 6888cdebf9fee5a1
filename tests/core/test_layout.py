"""The layout shows the architecture (docs/architecture.md): core/ is a few subpackages in
floors, none imports one above it, and no module of core/, addon/ or bench/ is part of an
import circle, deferred imports included. Read from the code's own import statements."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# core's floors, lowest first: a module may import its own floor and those below it.
# "" is core's top level (errors, limits, checks, arrays, optics, sampling, settings).
FLOORS = ["", "embree", "nodes", "scene", "io", "wavefront", "reference", "kernels",
          "integrator", "distributed", "cli"]
# The public API and the `python -m core` entry stand above every floor.
ENTRY = {"core", "core.__main__"}
MAX_TOP_LEVEL_MODULES = 20


def modules(package: str) -> dict[str, Path]:
    """Every module of a package folder under ROOT, by dotted name (a package by its own)."""
    found = {}
    for path in (ROOT / package).rglob("*.py"):
        parts = path.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


def imported(name: str, path: Path, known: dict) -> set[str]:
    """The modules of `known` that `path` imports anywhere in it (functions too)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parts = parts[:len(parts) - node.level + 1]
                base = ".".join(parts + ([node.module] if node.module else []))
            # `from pkg import mod` imports pkg.mod; `from pkg import name` imports pkg
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base
                       for a in node.names]
        else:
            continue
        for target in targets:
            # `import a.b.c` also runs a and a.b: count the deepest module we know
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def graph(package: str) -> dict[str, set[str]]:
    known = modules(package)
    return {name: imported(name, path, known) for name, path in known.items()}


def circles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The import circles of a graph: its strongly connected parts of two or more modules
    (Tarjan), each sorted."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            part = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                part.append(w)
                if w == v:
                    break
            if len(part) > 1:
                found.append(sorted(part))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def floor(module: str) -> int | None:
    """The floor of a core module (None: the entry points above all floors)."""
    if module in ENTRY:
        return None
    parts = module.split(".")
    return FLOORS.index(parts[1]) if len(parts) > 1 and parts[1] in FLOORS else 0


def upward_imports(edges: dict[str, set[str]]) -> list[str]:
    return [f"{a} (floor {FLOORS[floor(a)] or 'top level'}) imports {b} "
            f"(floor {FLOORS[floor(b)] if floor(b) is not None else 'entry'})"
            for a, targets in sorted(edges.items()) if floor(a) is not None
            for b in sorted(targets) if floor(b) is None or floor(b) > floor(a)]


@pytest.mark.parametrize("package", ["core", "addon", "bench"])
def test_no_import_circles(package):
    assert circles(graph(package)) == []


def test_no_core_module_imports_a_floor_above_its_own():
    assert upward_imports(graph("core")) == []


def test_every_core_subpackage_is_a_known_floor_and_says_what_it_may_import():
    for folder in sorted(p for p in (ROOT / "core").iterdir() if (p / "__init__.py").exists()):
        assert folder.name in FLOORS, f"core/{folder.name}/ is in no floor of FLOORS"
        doc = ast.get_docstring(ast.parse((folder / "__init__.py").read_text())) or ""
        assert "May import" in doc, f"core/{folder.name}/__init__.py"


def test_core_keeps_few_modules_at_its_top_level():
    top = sorted(p.name for p in (ROOT / "core").glob("*.py"))
    assert len(top) <= MAX_TOP_LEVEL_MODULES, top


def test_core_never_imports_blender_or_the_addon():
    for name, targets in graph("core").items():
        source = modules("core")[name].read_text()
        assert "import bpy" not in source, name
        assert not any(t.startswith("addon") for t in targets), name


def test_the_checker_sees_a_circle_and_an_upward_import():
    """The checks above can fail: a made-up graph with both faults is caught."""
    edges = {"core.scene.camera": {"core.integrator.render"},
             "core.integrator.render": {"core.scene.camera"}}
    assert circles(edges) == [["core.integrator.render", "core.scene.camera"]]
    assert upward_imports(edges) == ["core.scene.camera (floor scene) imports "
                                     "core.integrator.render (floor integrator)"]


def test_bench_imports_its_helpers_through_the_bench_package():
    """bench/ is a package of study folders: a module of it imports another one as
    `bench.<study>.<module>`, never by a bare name that only works with its folder on
    sys.path (`from metrics import ...`), deferred imports included."""
    stems = {p.stem for p in (ROOT / "bench").rglob("*.py")} - {"__init__"}
    bare = []
    for name, path in sorted(modules("bench").items()):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                tops = [a.name.split(".")[0] for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                tops = [node.module.split(".")[0]]
            else:
                continue
            bare += [f"{path.relative_to(ROOT)}:{node.lineno} imports {top}"
                     for top in tops if top in stems]
    assert bare == []

"""Fuzzing the scene loader and the CLI (hypothesis): valid scene documents, the same with one
value mutated, and the render command's options with values at and past every limit.

Each example must end in a scene (or an image and exit status 0) or in a clear error
(SceneError / SettingsError, exit status 2): never another exception, never a traceback,
never a file outside the output paths, and never a peak RSS above the memory budget.
CI runs a fixed (derandomized) set in about half a minute; FUZZ_EXAMPLES=1000 runs ten
times as many, randomly.
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import warnings

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import core
from core.__main__ import main
from core_helpers import ROOT

SCALE = int(os.environ.get("FUZZ_EXAMPLES", "0"))
FUZZ = settings(deadline=None, derandomize=not SCALE, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.function_scoped_fixture])
MEMORY_LIMIT = 1 << 30          # the CLI examples' --memory-limit, and their RSS bound


def examples(ci: int):
    return settings(FUZZ, max_examples=max(ci, ci * SCALE // 100))


          # the CLI examples' --memory-limit, and their RSS bound

# -- valid documents -------------------------------------------------------------------------
num = st.floats(-5, 5, allow_nan=False)
vec = st.lists(num, min_size=3, max_size=3)
direction = st.sampled_from([[0, 0, -1], [1, 1, -1], [0.3, -1, -2]])
colour = st.one_of(st.floats(0, 2), st.lists(st.floats(0, 2), min_size=3, max_size=3))
material = st.fixed_dictionaries({}, optional={
    "diffuse": colour, "specular": colour, "shininess": st.floats(0, 300), "reflect": colour,
    "transmit": colour, "ior": st.floats(1, 2.5), "emission": colour,
    "texture": st.fixed_dictionaries({"type": st.just("checker"), "scale": st.floats(0.5, 4)})})
shape = st.one_of(
    st.fixed_dictionaries({"type": st.just("sphere"), "center": vec,
                           "radius": st.floats(0.1, 2), "material": st.just("m")}),
    st.fixed_dictionaries({"type": st.just("plane"), "point": vec, "normal": direction}),
    st.fixed_dictionaries({"type": st.just("mesh"), "vertices": st.just(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0]]), "triangles": st.just([[0, 1, 2]])}),
    st.fixed_dictionaries({"type": st.just("generated"), "generator": st.just("uv_sphere"),
                           "params": st.fixed_dictionaries({"segments": st.integers(3, 8),
                                                            "rings": st.integers(2, 4)})}))
light = st.one_of(
    st.fixed_dictionaries({"type": st.just("point"), "position": vec,
                           "power": st.floats(0, 2000), "cast_shadow": st.booleans()}),
    st.fixed_dictionaries({"type": st.just("spot"), "position": vec, "direction": direction,
                           "spot_size": st.floats(1, 180), "blend": st.floats(0, 1)}),
    st.fixed_dictionaries({"type": st.just("sun"), "direction": direction,
                           "strength": st.floats(0, 5)}),
    st.fixed_dictionaries({"type": st.just("area"), "position": vec, "direction": direction,
                           "size_x": st.floats(0.1, 2), "shape": st.just("DISK")}))
document = st.fixed_dictionaries({
    "format": st.just("whitted-scene"), "version": st.just(1),
    "camera": st.fixed_dictionaries({"eye": st.just([0, -6, 2]), "target": st.just([0, 0, 0]),
                                     "width": st.integers(1, 8), "height": st.integers(1, 8),
                                     "fov_y": st.floats(10, 120)}),
    "materials": st.fixed_dictionaries({"m": material}),
    "objects": st.lists(shape, max_size=3), "lights": st.lists(light, max_size=2),
    "render": st.fixed_dictionaries({}, optional={"samples": st.integers(1, 2),
                                                  "max_depth": st.integers(0, 4),
                                                  "area_samples": st.integers(1, 2)})})

# -- mutations: one value replaced, a key removed or added ------------------------------------
NASTY = ["45", "false", "", "x" * 300, True, False, None, 0, -1, 3.5, 1e308, -1e39, 1e39,
         10**400, 2**63, math.nan, math.inf, [], [1, 2], [1, 2, 3, 4], {}, [[[[[]]]]],
         {"type": "sphere"}, "../../etc/passwd", "/etc/hostname"]


def paths(node, prefix=()):
    yield prefix
    children = node.items() if isinstance(node, dict) else (
        enumerate(node) if isinstance(node, list) else ())
    for key, child in children:
        yield from paths(child, (*prefix, key))


@st.composite
def mutated(draw):
    doc = json.loads(json.dumps(draw(document)))     # st.just's lists are shared: copy
    where = draw(st.sampled_from(list(paths(doc))[1:]))
    parent = doc
    for key in where[:-1]:
        parent = parent[key]
    action = draw(st.sampled_from(["replace", "replace", "delete", "add"]))
    if action == "replace":
        parent[where[-1]] = draw(st.sampled_from(NASTY))
    elif action == "delete" and isinstance(parent, dict):
        del parent[where[-1]]
    elif isinstance(parent, dict):
        parent[draw(st.sampled_from(["radious", "type", "path", "__proto__"]))] = draw(
            st.sampled_from(NASTY))
    return doc


def load_or_refuse(tmp_path, doc):
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(doc))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", core.SceneWarning)
            return core.load_scene(path)
    except core.SceneError as exc:
        assert str(exc).startswith("scene.json: ") or "scene.json" in str(exc)
        return None


@examples(60)
@given(doc=document)
def test_valid_documents_load_and_render_finite(tmp_path, doc):
    scene = load_or_refuse(tmp_path, doc)
    assert scene is not None
    result = core.render(scene, core.RenderSettings(samples=1, max_depth=3, area_samples=2,
                                                    threads=1))
    assert result.stats["nonfinite_pixels"] == 0


@examples(200)
@given(doc=mutated())
def test_mutated_documents_load_or_raise_a_scene_error(tmp_path, doc):
    scene = load_or_refuse(tmp_path, doc)
    if scene is not None:
        try:
            core.render(scene, core.RenderSettings(samples=1, max_depth=2, area_samples=1,
                                                   threads=1))
        except (core.SceneError, core.SettingsError):
            pass


# -- the CLI's options -----------------------------------------------------------------------
# Values at and beyond each limit; none that is valid and slow (the budget bounds memory,
# not time, so a valid 65,536 samples would simply take long).
OPTIONS = {
    "--samples": ["0", "-3", "1", "2", "65537", "1e3", "x"],
    "--max-depth": ["-1", "0", "3", "256", "257", "1000", "99999999999"],
    "--width": ["0", "-5", "1", "7", "32769", "1000000", "2.5"],
    "--height": ["0", "1", "5", "40000"],
    "--threads": ["-1", "0", "1", "1000"],
    "--area-samples": ["0", "1", "4097", "-2"],
    "--adaptive": ["-1", "0", "0.1", "2", "nan", "inf"],
    "--max-samples": ["0", "1", "4", "65537"],
    "--preset": ["draft", "best"],
    "--memory-limit": ["0", "1K", "64M", "lots"],
}
OUTPUTS = ["out.png", "out.npy", "out.jpg", "folder", "scene.json", "sub/dir/out.png", ""]


@st.composite
def cli_args(draw):
    chosen = draw(st.lists(st.sampled_from(sorted(OPTIONS)), max_size=4, unique=True))
    args = []
    for option in chosen:
        args += [option, draw(st.sampled_from(OPTIONS[option]))]
    output = draw(st.sampled_from(OUTPUTS))
    linear = draw(st.sampled_from([None, "lin.npy", "lin.png", "out.npy"]))
    return args, output, linear


def run_cli(tmp_path, doc, args, output, linear, runner):
    (tmp_path / "folder").mkdir(exist_ok=True)
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps(doc))
    before = {p for p in tmp_path.rglob("*")}
    argv = ["render", str(scene), "-o", str(tmp_path / output) if output else "", "--quiet",
            *args]
    if linear:
        argv += ["--linear", str(tmp_path / linear)]
    if "--memory-limit" not in args:
        argv += ["--memory-limit", str(MEMORY_LIMIT)]
    code = runner(argv)
    assert code in (0, 2), code
    made = {p for p in tmp_path.rglob("*")} - before
    allowed = {tmp_path / output, tmp_path / (linear or output)}
    allowed |= {p for a in allowed for p in a.parents}
    assert made <= allowed, made - allowed
    return code


def in_process(argv):
    try:
        return main(argv)
    except SystemExit as exc:           # argparse refusing an option: status 2, no traceback
        return exc.code


@examples(60)
@given(doc=st.one_of(document, mutated()), call=cli_args())
def test_cli_options_end_in_an_image_or_a_clear_error(tmp_path, doc, call):
    run_cli(tmp_path, doc, *call, runner=in_process)


@examples(8)
@given(doc=st.one_of(document, mutated()), call=cli_args())
def test_cli_in_a_process_of_its_own_prints_no_traceback(tmp_path, doc, call, installed):
    def subprocess_runner(argv):
        code, stderr, peak = run_measured(["-m", "core", *argv], timeout=120)
        assert "Traceback" not in stderr, stderr
        assert code == 0 or "error:" in stderr, stderr
        assert peak < MEMORY_LIMIT, f"the CLI peaked at {peak / 2**20:.0f} MiB"
        return code
    run_cli(tmp_path, doc, *call, runner=subprocess_runner)


@pytest.fixture(scope="module")
def installed():
    """Every kernel in Numba's cache first, as after an install's first render: a CLI child
    that compiles them itself (the first one in a fresh clone did) peaks at over 1 GiB."""
    from core.integrator.render import prepare_backend
    prepare_backend(complete=True)


# A child's peak RSS counts the memory it was forked from (Linux keeps the larger of the
# mm's high-water marks across fork and exec), and pytest's process passes 1 GiB after the
# suite's earlier tests: so a small Python in between forks the CLI itself and reports it.
_PEAK_OF_CHILD = """import os, sys
pid = os.fork()
if pid == 0:
    os.execv(sys.executable, [sys.executable] + sys.argv[2:])
_, status, usage = os.wait4(pid, 0)
with open(sys.argv[1], "w") as f:
    f.write(str(usage.ru_maxrss))
sys.exit(os.waitstatus_to_exitcode(status) % 256)
"""


def run_measured(argv, timeout: float) -> tuple[int, str, int]:
    """(exit status, stderr, peak RSS in bytes) of `python *argv`: its own high-water
    mark, through _PEAK_OF_CHILD."""
    with tempfile.TemporaryDirectory() as tmp:
        peak_file = os.path.join(tmp, "peak")
        run = subprocess.run([sys.executable, "-c", _PEAK_OF_CHILD, peak_file, *argv],
                             cwd=ROOT, capture_output=True, text=True, timeout=timeout)
        with open(peak_file) as f:
            peak = int(f.read()) * 1024
    return run.returncode, run.stderr, peak

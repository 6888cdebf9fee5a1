"""Start-up, measured (issue 21 item 5): the kernels' first compile as the add-on runs it
(addon/compile_kernels.py, in a process of its own, into an empty cache), a process made
ready from the warm cache, and `python -m core render` of three_spheres at 64x36 as a
whole process, with its prediction and with --no-predict. Also what the interpreter's own
teardown would cost (python -m core skips it): the same small render ended by sys.exit
against os._exit.

    .venv/bin/python bench/performance/startup.py     # about 3 min on 2 cores
    .venv/bin/python bench/performance/startup.py --against ../other-checkout

With --against, the two `python -m core render` rows are also measured for another
checkout (its own .venv, its Numba cache warmed first), the two alternating process by
process: these machines' speed moves by half within a day, so only such a pair compares.

Writes the "startup" section of docs/performance.md and docs/startup.json.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from datetime import date
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench.common.checkouts import checkout_label  # noqa: E402
from bench.common.sections import update_section  # noqa: E402
from bench.performance.throughput import compile_times, load_text  # noqa: E402

RUNS = 5
SMALL = ["--width", "64", "--height", "36", "--quiet"]
TEARDOWN = """
import os, sys
sys.path.insert(0, {root!r})
import core
from core.io.scenefile import load_scene
scene = load_scene({scene!r})
scene.camera.width, scene.camera.height = 64, 36
core.render(scene, core.RenderSettings())
sys.stdout.flush()
if sys.argv[1] == "os._exit":
    os._exit(0)
"""


def timed(cmd, env=None, cwd=ROOT) -> tuple[float, float]:
    """(wall seconds, CPU seconds of the child) of one process, start to exit."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(cmd, cwd=cwd, check=True, capture_output=True, env=env)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def medians(samples: list) -> dict:
    walls, cpus = sorted(s[0] for s in samples), sorted(s[1] for s in samples)
    return {"wall_s": walls[len(walls) // 2], "cpu_s": cpus[len(cpus) // 2],
            "best_wall_s": walls[0]}


def median_of(cmd, runs: int = RUNS, env=None) -> dict:
    return medians([timed(cmd, env) for _ in range(runs)])


def alternating(commands: dict, runs: int = RUNS) -> dict:
    """commands: name -> (command, folder); each run once per round, in turn."""
    samples = {name: [] for name in commands}
    for _ in range(runs):
        for name, (cmd, cwd) in commands.items():
            samples[name].append(timed(cmd, cwd=cwd))
    return {name: medians(found) for name, found in samples.items()}


def background_compile() -> dict:
    """The add-on's compile process into an empty cache, then again into the warm one."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cmd = [sys.executable, str(ROOT / "addon" / "compile_kernels.py"), "whitted_bench",
               str(ROOT)]
        cold, cold_cpu = timed(cmd, env)
        warm, _ = timed(cmd, env)
    # A cache is loadable only under the module name it was written under (whitted_bench
    # above): the ready-from-cache figure is the checkout's own, `core`.
    in_process, ready = compile_times()
    return {"cold_s": cold, "cold_cpu_s": cold_cpu, "warm_check_s": warm,
            "cold_in_process_s": in_process, "ready_and_32x18_s": ready}


def small_render(root: Path, out: Path) -> list[str]:
    python = root / ".venv" / "bin" / "python"
    return [str(python if python.exists() else sys.executable), "-m", "core", "render",
            str(root / "scenes" / "three_spheres.json"), "-o", str(out), *SMALL]


def whole_process(against: Path | None = None) -> dict:
    scene = str(ROOT / "scenes" / "three_spheres.json")
    with tempfile.TemporaryDirectory() as tmp:
        roots = {"": ROOT} | ({"against_": against} if against else {})
        commands = {}
        for prefix, root in roots.items():
            base = small_render(root, Path(tmp) / f"{prefix}x.png")
            subprocess.run(base, cwd=root, check=True, capture_output=True)   # caches warm
            commands[prefix + "predicted"] = (base, root)
            commands[prefix + "no_predict"] = (base + ["--no-predict"], root)
        out = alternating(commands)
        script = TEARDOWN.format(root=str(ROOT), scene=scene)
        out["sys_exit"] = median_of([sys.executable, "-c", script, "sys.exit"])
        out["os_exit"] = median_of([sys.executable, "-c", script, "os._exit"])
    return out


def report(m: dict) -> list[str]:
    c, p = m["compile"], m["process"]
    met = lambda ok: "met" if ok else "not met"  # noqa: E731
    lines = [
        "## Start-up (bench/performance/startup.py)", "",
        f"Measured by `.venv/bin/python bench/performance/startup.py` on {m['date']} on this "
        f"project's 2-core machine, {m['load_before']} before and {m['load_after']} after "
        "(shared with other work: wall times move with it; CPU times less). Medians of "
        f"{RUNS} processes.", "",
        "| figure | wall s | CPU s | target (issue 21) | |",
        "|---|---|---|---|---|",
        f"| first compile, the add-on's background process, empty cache | {c['cold_s']:.1f} | "
        f"{c['cold_cpu_s']:.1f} | ≤ 30 | {met(c['cold_s'] <= 30)} |",
        f"| the same process, cache warm (finds the stamp, exits) | {c['warm_check_s']:.2f} | "
        "| | |",
        f"| first compile inside a render's own process (`prepare_backend`), for comparison | "
        f"{c['cold_in_process_s']:.1f} | | | |",
        f"| a process ready from the cache and through a 32x18 render | "
        f"{c['ready_and_32x18_s']:.2f} | | ≤ 0.3 | {met(c['ready_and_32x18_s'] <= 0.3)} |",
        f"| `python -m core render` 64x36, whole process | {p['predicted']['wall_s']:.2f} | "
        f"{p['predicted']['cpu_s']:.2f} | ≤ 0.6 | {met(p['predicted']['wall_s'] <= 0.6)} |",
        f"| the same with `--no-predict` | {p['no_predict']['wall_s']:.2f} | "
        f"{p['no_predict']['cpu_s']:.2f} | ≤ 0.6 | {met(p['no_predict']['wall_s'] <= 0.6)} |",
        f"| a 64x36 render in Python, ended by sys.exit (interpreter teardown) | "
        f"{p['sys_exit']['wall_s']:.2f} | {p['sys_exit']['cpu_s']:.2f} | | |",
        f"| the same ended by os._exit (what `python -m core` does) | "
        f"{p['os_exit']['wall_s']:.2f} | {p['os_exit']['cpu_s']:.2f} | | |",
        "",
        "The background compile runs as soon as the add-on is enabled, so a user's first "
        "render after an install waits only for what is left of it (addon/kernel_compile.py). "
        "`python -m core` ends without tearing the interpreter down: freeing the loaded "
        "kernels' LLVM modules one by one is the difference between the last two rows. The "
        "prediction's pilot of a frame this small is the frame itself, traced twice (once "
        "untimed, to load the kernels and build the BVH): the two `python -m core render` "
        "rows say what it costs in this run.",
    ]
    if "against_predicted" in p:
        lines += [
            "", f"The same two rows for the checkout at `{m['against']}`, the checkouts "
            "alternating process by process in this run:", "",
            "| `python -m core render` 64x36, whole process | this checkout s | that one s |",
            "|---|---|---|",
            f"| with the prediction | {p['predicted']['wall_s']:.2f} | "
            f"{p['against_predicted']['wall_s']:.2f} |",
            f"| `--no-predict` | {p['no_predict']['wall_s']:.2f} | "
            f"{p['against_no_predict']['wall_s']:.2f} |"]
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--against", type=Path, help="another checkout, for the process rows")
    args = parser.parse_args()
    m = {"date": date.today().isoformat(), "load_before": load_text()}
    if args.against:
        m["against"] = checkout_label(args.against.resolve())
    m["compile"] = background_compile()
    print(f"compile: {m['compile']}", flush=True)
    m["process"] = whole_process(args.against.resolve() if args.against else None)
    print(f"process: {m['process']}", flush=True)
    m["load_after"] = load_text()
    (ROOT / "docs" / "startup.json").write_text(json.dumps(m, indent=1) + "\n")
    update_section(ROOT / "docs" / "performance.md", "startup", report(m))


if __name__ == "__main__":
    main()

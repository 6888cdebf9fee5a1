"""Compile every kernel into Numba's cache, in a process of its own: run by the add-on as
soon as it is enabled (addon/kernel_compile.py), so that the first compile after an
install (40-60 s on 2 cores) never runs in Blender's process, where compiling holds the
GIL that the UI needs.

    python compile_kernels.py PACKAGE ROOT

PACKAGE is the add-on's module name (e.g. bl_ext.user_default.whitted) and ROOT its
folder. The kernels are imported under that same name, as Blender imports them: Numba's
cache keeps what a kernel was compiled under. The add-on's own __init__ needs bpy, so the
package and its parents are made here as bare packages. Prints one line per event, read
by the add-on: "total N", "compiled K" for each kernel compiled, "done compiled|cached
SECONDS", or "failed MESSAGE". No bpy here.
"""
import importlib
import sys
import time
import types


def bare_packages(package: str, root: str) -> None:
    parts = package.split(".")
    for i in range(1, len(parts) + 1):
        name = ".".join(parts[:i])
        module = types.ModuleType(name)
        module.__path__ = [root] if i == len(parts) else []
        sys.modules[name] = module


def say(line: str) -> None:
    print(line, flush=True)


def main(package: str, root: str) -> int:
    start = time.perf_counter()
    bare_packages(package, root)
    from numba.core import event

    kernels = importlib.import_module(f"{package}.core.kernels")
    warmup = importlib.import_module(f"{package}.core.integrator.warmup")
    render = importlib.import_module(f"{package}.core.integrator.render")
    ours = {id(d) for d in warmup.dispatchers(kernels)}
    say(f"total {len(ours)}")

    class Progress(event.Listener):
        done = 0

        def on_start(self, ev):
            pass

        def on_end(self, ev):
            if id(ev.data["dispatcher"]) in ours:
                Progress.done += 1
                say(f"compiled {Progress.done}")

    with event.install_listener("numba:compile", Progress()):
        compiled = warmup.warm_up(render.render)
    say(f"done {'compiled' if compiled else 'cached'} {time.perf_counter() - start:.1f}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1], sys.argv[2]))
    except Exception as err:        # the add-on shows it; renders then compile themselves
        say(f"failed {type(err).__name__}: {err}")
        sys.exit(1)

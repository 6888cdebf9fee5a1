"""Frames and tiles on a Dask cluster (docs/distributed.md), or in this process.

A runner hands out tasks and gives results back as they finish: OnDask on a cluster
(existing, or a LocalCluster this module starts and stops), InProcess without one (a farm
manager's one task per frame, tests). Dask reschedules a task whose worker died on
another worker by itself; the client checks before the first task that every worker runs
the same core and dependencies (core/distributed/worker_check.py), since otherwise the bits differ.
Dask is imported only here and only when a cluster is asked for.
"""
from __future__ import annotations

import contextlib
import os
import socket
import tempfile
import time
import uuid
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Iterator

import numpy as np

from ..integrator.shutter import render
from ..io.bundle import bundle_bytes, load_bundle_with_settings, read_manifest, write_bundle_bytes
from ..settings import RenderSettings
from . import worker_check
from .tiles import HALO, Assembly, TileResult, render_tile

Progress = Callable[[int, int], None]
# Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536, which turns off glibc's
# adaptive mmap threshold: every large NumPy temporary is then a fresh mmap whose pages
# fault in again. Measured here: a 480x270 render 13.1 s in such a worker, 3.6 s without
# (3.7 s in a plain process), with 14x the page faults.
TRIM_SETTING = "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_"
TRIM_VARIABLE = "MALLOC_TRIM_THRESHOLD_"


class DistributedError(RuntimeError):
    """The cluster cannot do the job: unreachable, no workers, mismatched workers, a task
    that kept killing its workers. The message says which and what to do."""


# -- runners ---------------------------------------------------------------------------------
class InProcess:
    """Run every task here, one after the other."""
    workers = 1

    def scatter(self, value):
        return value

    def run(self, fn, argument_lists, in_flight=None) -> Iterator[tuple[int, object]]:
        for i, args in enumerate(argument_lists):
            yield i, fn(*args)


class OnDask:
    """Run tasks on a Dask client's workers."""

    def __init__(self, client):
        self.client = client
        self.workers = max(1, len(client.scheduler_info()["workers"]))

    def scatter(self, value):
        # Every worker holds a copy: a dead worker's tiles find the scene elsewhere.
        return self.client.scatter(value, broadcast=True)

    def run(self, fn, argument_lists, in_flight: int | None = None
            ) -> Iterator[tuple[int, object]]:
        """(index, result) as tasks finish; at most `in_flight` handed out at a time."""
        from distributed import as_completed
        from distributed.client import FutureCancelledError
        from distributed.scheduler import KilledWorker

        pending = iter(enumerate(argument_lists))
        index = {}
        job = uuid.uuid4().hex[:8]

        def submit_next(queue):
            for i, args in pending:
                # The key names the task: "whitted-render_tile-<index>-<job>".
                future = self.client.submit(fn, *args, key=f"whitted-{fn.__name__}-{i}-{job}")
                index[future.key] = i
                queue.add(future)
                return

        window = in_flight or len(argument_lists)
        queue = as_completed()
        for _ in range(window):
            submit_next(queue)
        for future in queue:
            try:
                result = future.result()
            except KilledWorker as exc:
                raise DistributedError(
                    f"task {index[future.key]} was running on workers that died each time "
                    f"({exc}); a worker may be running out of memory: give it more or use "
                    f"smaller tiles") from None
            except FutureCancelledError:
                raise DistributedError("the cluster cancelled the job (scheduler gone?)") from None
            yield index.pop(future.key), result
            future.release()
            submit_next(queue)


@contextlib.contextmanager
def dask_runner(scheduler: str | None = None, local_workers: int | None = None,
                threads_per_worker: int = 1, timeout: float = 30.0):
    """An OnDask runner on the cluster at `scheduler`, or on a LocalCluster of
    `local_workers` processes on 127.0.0.1 that is stopped again on the way out."""
    import dask
    from distributed import Client, LocalCluster

    cluster = None
    try:
        if scheduler:
            client = _connect(Client, scheduler, timeout)
        else:
            with dask.config.set({TRIM_SETTING: None}):
                cluster = _local_cluster(LocalCluster, local_workers, threads_per_worker)
            client = Client(cluster)
        with client:
            _wait_for_workers(client, scheduler, timeout)
            check_workers(client)
            yield OnDask(client)
    finally:
        if cluster is not None:
            cluster.close()


def _local_cluster(cluster_class, workers: int, threads_per_worker: int):
    try:
        return cluster_class(n_workers=workers, threads_per_worker=threads_per_worker,
                             processes=True, host="127.0.0.1", dashboard_address=None,
                             silence_logs=40)
    except Exception as exc:     # Dask raises plain exceptions when a worker cannot start
        raise DistributedError(
            f"could not start {workers} local Dask workers ({type(exc).__name__}: {exc}); "
            f"worker processes are spawned, so the calling script must be a file with an "
            f"`if __name__ == \"__main__\":` guard") from None


def _connect(client_class, scheduler: str, timeout: float):
    try:
        return client_class(scheduler, timeout=f"{timeout}s")
    except (OSError, TimeoutError) as exc:
        raise DistributedError(f"cannot reach the Dask scheduler at {scheduler} ({exc}); start "
                               f"it with `dask scheduler` (docs/distributed.md)") from None


def _wait_for_workers(client, scheduler: str | None, timeout: float) -> None:
    try:
        client.wait_for_workers(1, timeout=timeout)
    except TimeoutError:
        raise DistributedError(f"no worker joined the scheduler at {scheduler} within "
                               f"{timeout:.0f} s; start one with `dask worker {scheduler}`") from None


def check_workers(client) -> dict:
    """Raise DistributedError unless every worker runs this client's core and dependencies."""
    import cloudpickle
    # By value, so that the check also runs where the worker's own core is missing or old.
    cloudpickle.register_pickle_by_value(worker_check)
    expected = worker_check.environment()
    found = client.run(worker_check.environment)
    problems = [f"worker {address}: " + "; ".join(diff) for address, env in sorted(found.items())
                if (diff := worker_check.differences(expected, env))]
    if problems:
        raise DistributedError(
            "workers do not run the same renderer as this client, so their pixels would differ: "
            + " | ".join(problems) + ". Install the same checkout and requirements.txt on every "
            "worker (docs/distributed.md)")
    trimmed = sorted(a for a, v in client.run(os.environ.get, TRIM_VARIABLE).items() if v)
    if trimmed:
        warnings.warn(f"{len(trimmed)} worker(s) run with {TRIM_VARIABLE} set (Dask's default), "
                      f"which makes renders several times slower; start them with the "
                      f"config in docs/distributed.md ({', '.join(trimmed[:3])})",
                      RuntimeWarning, stacklevel=2)
    return found


# -- one frame in tiles ----------------------------------------------------------------------
@dataclass
class TiledRender:
    image: np.ndarray
    passes: dict
    tiles: list[TileResult]
    makespan: float                  # seconds from the first tile handed out to the last back
    rays: dict = field(default_factory=dict)


def render_tiles(runner, scene, settings: RenderSettings, windows: list, *,
                 progress: Progress | None = None, halo: int = HALO) -> TiledRender:
    """Render `scene` as `windows` (x0, y0, x1, y1) tiles and assemble every pass."""
    cam = scene.camera
    assembly = Assembly(cam.width, cam.height)
    start = time.perf_counter()
    shared = runner.scatter(scene)
    results = []
    for done, (_, tile) in enumerate(runner.run(render_tile, [(shared, settings, w, halo)
                                                              for w in windows]), start=1):
        assembly.add(tile)
        results.append(tile)
        if progress is not None:
            progress(done, len(windows))
    if not assembly.complete:
        raise DistributedError("the tiles do not cover the frame")
    rays = _sum_rays(t.stats["rays"] for t in results)
    return TiledRender(assembly.image, assembly.passes, results,
                       time.perf_counter() - start, rays)


def _sum_rays(per_task: Iterable[dict]) -> dict:
    total: dict = {}
    for rays in per_task:
        for kind, n in rays.items():
            total[kind] = total.get(kind, 0) + n
    return total


# -- frames from bundles ---------------------------------------------------------------------
@dataclass
class FrameResult:
    frame: int | None
    image: np.ndarray
    passes: dict | None
    stats: dict
    worker: str = ""


def render_bundle(folder, overrides: dict | None = None, passes: bool = False) -> FrameResult:
    """Render a bundle with its own render settings, `overrides` (threads, …) on top."""
    scene, section = load_bundle_with_settings(folder)
    settings = RenderSettings(**{**section, **(overrides or {})})
    result = render(scene, settings)
    return FrameResult(read_manifest(folder, verify=False).get("frame"), result.image,
                       result.passes if passes else None, result.stats,
                       f"{socket.gethostname()}:{os.getpid()}")


def render_bundle_files(files: dict, overrides: dict | None, passes: bool) -> FrameResult:
    """render_bundle on a worker without the client's file system: the files came along."""
    with tempfile.TemporaryDirectory(prefix="whitted-bundle-") as folder:
        return render_bundle(write_bundle_bytes(files, folder), overrides, passes)


def render_frames(runner, bundles: list, overrides: dict | None = None, *,
                  passes: bool = False, on_frame: Callable[[int, FrameResult], None],
                  progress: Progress | None = None) -> float:
    """One task per bundle; on_frame(index, result) as each frame comes back (outputs are
    written there, so that no more than the frames in flight are held). Returns seconds."""
    start = time.perf_counter()
    if isinstance(runner, InProcess):
        fn, args = render_bundle, [(Path(b), overrides, passes) for b in bundles]
    else:
        fn, args = render_bundle_files, _LazyBundles(bundles, overrides, passes)
    # Two frames per worker in flight: one rendering, one on its way.
    for done, (i, frame) in enumerate(runner.run(fn, args, in_flight=2 * runner.workers),
                                      start=1):
        on_frame(i, frame)
        if progress is not None:
            progress(done, len(bundles))
    return time.perf_counter() - start


class _LazyBundles:
    """Argument lists that read each bundle's bytes only when its task is handed out."""

    def __init__(self, bundles, overrides, passes):
        self.bundles, self.overrides, self.passes = list(bundles), overrides, passes

    def __len__(self):
        return len(self.bundles)

    def __iter__(self):
        for folder in self.bundles:
            yield bundle_bytes(folder), self.overrides, self.passes

"""Meshes drawn more than once → one core mesh each, and core instances of it.

Collection instances, particle instances, geometry-nodes instances and linked duplicates
all reach the exporter as uses of one evaluated mesh (MeshCollector's key: the mesh data,
or the original object). Each such mesh goes to core once, in object space; every use is
a core instance with its matrix, its Object Info Random, object colour and pass index,
and, where its materials differ from the first use's, materials of its own (one per
material of the core mesh, core/scene/instances.py).

The core mesh takes the first use's materials. Uses whose slots group the triangles
differently (two slots with one material in one object, two in another: object-linked
materials) cannot share it; each such grouping gets a core mesh of its own.
"""
from __future__ import annotations

import numpy as np

from .mesh import INSTANCE_MIN, LocalMesh


def _slot_effect(local: LocalMesh, table: np.ndarray, used: np.ndarray) -> np.ndarray:
    """The scene material each used slot gets from `table` (MeshCollector's clipping)."""
    if len(table) == 0:
        return np.zeros(len(used), np.int64)
    return np.asarray(table)[np.clip(used, 0, len(table) - 1)]


def add_instanced(scene, collector, poll) -> int:
    """Add every mesh drawn INSTANCE_MIN times or more to `scene` as a mesh and its
    instances; returns how many instances."""
    count = 0
    for key, uses in collector._instances.items():
        if len(uses) < INSTANCE_MIN:
            continue
        poll.now()
        local = collector._cache[key]
        used, slot_of = np.unique(local.slots, return_inverse=True)
        groupings: dict = {}
        for matrix, table, values in uses:
            effect = _slot_effect(local, table, used)
            grouping = tuple(np.unique(effect, return_inverse=True)[1].tolist())
            groupings.setdefault(grouping, []).append((matrix, effect, values))
        for members in groupings.values():
            _add_mesh_and_instances(scene, local, slot_of, members, key)
            count += len(members)
    return count


def add_moving(scene, collector, poll) -> tuple[dict, dict, dict]:
    """Every use that moves or deforms over the shutter as a core mesh and one instance
    of it; returns ({core instance index: (S, 4, 4) matrices}, {core mesh index: (S, C, 3)
    positions}, {core mesh index: (S, C, 3) normals}) for core Motion."""
    steps, shapes, normals = {}, {}, {}
    for key, matrix, table, values, motion, deform in collector.moving:
        poll.now()
        local = collector._cache[key]
        used, slot_of = np.unique(local.slots, return_inverse=True)
        effect = _slot_effect(local, table, used)
        _add_mesh_and_instances(scene, local, slot_of, [(matrix, effect, values)], key)
        if motion is not None:
            steps[len(scene.instances) - 1] = motion
        if deform is not None:
            shapes[len(scene.meshes) - 1], normals[len(scene.meshes) - 1] = deform
    return steps, shapes, normals


def _add_mesh_and_instances(scene, local: LocalMesh, slot_of, members, key) -> None:
    first = members[0][1]
    materials = first[slot_of].astype(np.int32)
    mesh = scene.add_mesh(local.positions, local.triangles, materials, normals=local.normals,
                          uvs=local.uvs, name=f"instanced mesh {len(scene.meshes)}",
                          colors=local.colors)
    palette = np.unique(materials)
    # Where each core material of the mesh first comes from among the used slots.
    source = np.array([int(np.flatnonzero(first == m)[0]) for m in palette])
    by_override: dict = {}
    for matrix, effect, values in members:
        own = effect[source]
        override = None if np.array_equal(own, palette) else tuple(own.tolist())
        by_override.setdefault(override, []).append((matrix, values))
    for override, group in by_override.items():
        matrices = np.array([m for m, _ in group])
        scene.add_instances(mesh, matrices,
                            None if override is None else np.array(override, np.int64),
                            random=np.array([v[0] for _, v in group]),
                            color=np.array([v[1] for _, v in group]),
                            pass_index=np.array([v[2] for _, v in group], np.int32))

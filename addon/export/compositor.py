"""The compositor of a final render: what it reads of Whitted's passes, for the report.

Blender composites after the engine has filled the render result. A Render Layers node
offers every pass of the engine the file was made with, and links from passes that Whitted
never writes (Cycles' Ambient Occlusion, Shadow Catcher, Cryptomatte, …), or writes only
when the view layer asks (Diffuse Direct, Emission, …), stay in the file when the engine
is switched: the compositor then reads them as empty, black, and says nothing. Each such
link is named here, once per node and pass.

Where the compositor lives: Blender 4.x has `scene.node_tree`, used when `scene.use_nodes`;
5.0 moved it to a node group, `scene.compositing_node_group`; 5.3 keeps a stack of
`scene.compositor_effects`, each with its node group and `enable_for_render` (there
`use_nodes` and `compositing_node_group` are deprecated, and `use_nodes` no longer turns
anything off). In every version `render.use_compositing` (Post Processing → Compositing)
decides whether it runs at all.
"""
from __future__ import annotations

import warnings

from .. import data_passes, light_passes
from ..result import EFFECT_PASSES
from .report import ExportReport

RENDER_LAYERS = "CompositorNodeRLayers"
ALWAYS = ("Image", "Alpha")                      # the Combined pass
# Passes Whitted writes when the view layer asks for them, and where it asks.
OPTIONAL = {"Depth": ("use_pass_z", "View Layer → Passes → Data → Z"),
            "Normal": ("use_pass_normal", "View Layer → Passes → Data → Normal")}
EFFECT_SWITCH = "View Layer → Whitted Passes → Effect Passes"
WHITTED_PASSES = tuple(name for name, *_ in EFFECT_PASSES.values())


def render_trees(scene) -> list:
    """The compositor node trees that run after a final render of `scene` (none when
    compositing is off)."""
    if not scene.render.use_compositing:
        return []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        effects = getattr(scene, "compositor_effects", None)
        if effects is not None:                                      # Blender 5.3+
            return [e.node_group for e in effects
                    if e.enable_for_render and e.node_group is not None]
        if not getattr(scene, "use_nodes", True):
            return []
        if hasattr(scene, "compositing_node_group"):                 # Blender 5.0–5.2
            group = scene.compositing_node_group
            return [group] if group is not None else []
        tree = getattr(scene, "node_tree", None)                     # Blender 4.x
        return [tree] if tree is not None else []


def report_compositor(scene, view_layer, report: ExportReport) -> None:
    """Name every pass that the compositor reads from this render's view layer and that
    Whitted leaves empty. `scene` is the one rendered (evaluated or original)."""
    original = getattr(scene, "original", scene)
    for tree in render_trees(original):
        for node, group in _render_layers(tree):
            if node.mute or not _reads(node, original, view_layer):
                continue
            for socket in node.outputs:
                readers = [link.to_node.name for link in socket.links
                           if not link.is_muted and not link.to_node.mute]
                if readers:
                    why = _missing(socket.name, original, view_layer)
                    if why is not None:
                        where = f" in group {group!r}" if group else ""
                        into = ", ".join(repr(r) for r in dict.fromkeys(readers))
                        report.warn(f"compositor node {node.name!r}{where}",
                                    f"reads the {socket.name} pass (into {into}), which "
                                    f"{why}")


def _render_layers(tree, group: str | None = None, seen: set | None = None):
    """Render Layers nodes of the tree and of the node groups it uses."""
    seen = set() if seen is None else seen
    if tree.as_pointer() in seen:
        return
    seen.add(tree.as_pointer())
    for node in tree.nodes:
        if node.bl_idname == RENDER_LAYERS:
            yield node, group
        elif getattr(node, "node_tree", None) is not None and not node.mute:
            yield from _render_layers(node.node_tree, node.node_tree.name, seen)


def _reads(node, scene, view_layer) -> bool:
    """Whether the node reads this render: this scene (another scene is rendered by its
    own engine) and this view layer (each view layer's render reports its own)."""
    source = node.scene if node.scene is not None else scene
    return source.name == scene.name and node.layer == view_layer.name


def _missing(name: str, scene, view_layer) -> str | None:
    """The rest of the report line about the pass `name` ("... which" it continues), or
    None when Whitted writes it."""
    if name in ALWAYS:
        return None
    if name in OPTIONAL:
        switch, where = OPTIONAL[name]
        if getattr(view_layer, switch, False):
            return None
        return (f"is off in view layer {view_layer.name!r}: it is empty (black) in "
                f"Whitted's render (turn on {where})")
    data = _data_switch(name)
    if data is not None:
        wanted, where = data
        if wanted(view_layer):
            return None
        return (f"is off in view layer {view_layer.name!r}: it is empty (black) in "
                f"Whitted's render (turn on {where})")
    light = light_passes.by_name(name)
    if light is not None:
        if light.is_on(view_layer):
            return None
        return (f"is off in view layer {view_layer.name!r}: it is empty (black) in "
                f"Whitted's render (turn on {light.panel})")
    if name in WHITTED_PASSES:
        settings = getattr(scene, "whitted", None)
        if settings is not None and settings.effect_passes:
            return None
        return (f"is off: it is empty (black) in Whitted's render (turn on "
                f"{EFFECT_SWITCH})")
    return ("Whitted does not write: it is empty (black) in Whitted's render (Whitted "
            "writes Combined, Depth, Normal, Position, Vector, Mist, Object and Material "
            "Index, UV, AO, Denoising Data, Cycles' light passes and its own Whitted "
            "passes)")


def _data_switch(name: str):
    """(the view-layer test, where to switch it on) of a data pass Whitted derives."""
    if name == data_passes.VECTOR[0]:
        return data_passes.wants_vector, "View Layer → Passes → Data → Vector"
    if name == data_passes.POSITION[0]:
        return data_passes.wants_position, "View Layer → Passes → Data → Position"
    if name in [d[0] for d in data_passes.DENOISING]:
        return data_passes.wants_denoising, "View Layer → Passes → Data → Denoising Data"
    first_hit = data_passes.first_hit_by_name(name)
    if first_hit is not None:
        return first_hit.is_on, first_hit.panel
    return None


def compositor_warnings(scene, view_layer) -> list[str]:
    """The report lines of report_compositor, for a final render's report."""
    report = ExportReport()
    report_compositor(scene, view_layer, report)
    return report.warnings

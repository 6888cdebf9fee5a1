"""Material, light and world thumbnails: Blender calls the engine's render() with
is_preview set, on its preview scene at icon or preview size; Whitted renders that with
the Draft preset and no report lines. A stand-in engine plays Blender's part here; in the
window test (tests/ui) Blender itself asks for a material's thumbnail."""
import numpy as np
import pytest

from blender_helpers import add_camera, add_light, add_sphere, bpy, node_material
from test_result_writer import StandInEngine, top_down


class PreviewEngine(StandInEngine):
    """What final.render reads of Blender's engine during a thumbnail render."""
    is_preview = True

    def __init__(self, width, height):
        super().__init__(width, height, passes=())
        self.reports, self.progress = [], []

    def update_progress(self, value):
        self.progress.append(value)

    def update_stats(self, _stats, _info):
        pass

    def escape_pressed(self):
        return False

    def report(self, kinds, text):
        self.reports.append((set(kinds), text))


def preview_scene(scene, size):
    """Like Blender's preview scene: a sphere of the material under lights, a world."""
    scene.render.resolution_x = scene.render.resolution_y = size
    sphere = add_sphere((0, 0, 0), radius=1.0,
                        material=node_material("thumb", "ShaderNodeBsdfPrincipled",
                                               **{"Base Color": (0.8, 0.2, 0.1, 1.0)}))
    add_light(scene, "AREA", location=(2, -3, 4), energy=400.0, target=(0, 0, 0), size=1.0)
    add_light(scene, "POINT", location=(-3, -2, 2), energy=200.0)
    add_camera(scene, (0, -4.5, 0.5), (0, 0, 0))
    world = bpy.data.worlds.new("thumb world")
    world.color = (0.05, 0.05, 0.08)
    scene.world = world
    scene.whitted.max_depth = 12          # the Draft preset must win over these
    scene.whitted.samples = 16
    return sphere


@pytest.mark.parametrize("size", [32, 128])
def test_a_thumbnail_is_a_quick_draft_render_without_report_lines(scene, size):
    from whitted.addon import final
    preview_scene(scene, size)
    final.render(PreviewEngine(size, size), bpy.context.evaluated_depsgraph_get())  # warm
    engine = PreviewEngine(size, size)
    previous = final.PREVIEWS[-1]
    final.render(engine, bpy.context.evaluated_depsgraph_get())
    assert engine.reports == []
    record = final.PREVIEWS[-1]
    assert record is not previous              # this render recorded itself
    assert record["pixels"] == size * size
    assert record["seconds"] < 5.0     # 0.07-0.1 s measured; generous for a shared machine
    image = top_down(engine.canvas["Combined"])
    centre = image[size // 2 - 2:size // 2 + 2, size // 2 - 2:size // 2 + 2, :3]
    corner = image[:3, :3, :3]
    # The lit sphere is reddish and brighter than the world behind it; alpha is 1.
    assert centre[..., 0].mean() > centre[..., 2].mean() > 0
    assert centre.mean() > corner.mean() > 0
    assert np.allclose(image[..., 3], 1.0)
    assert engine.progress and engine.progress[-1] == pytest.approx(1.0)


def test_a_thumbnail_uses_the_draft_preset_not_the_scene_settings(scene, monkeypatch):
    from whitted.addon import final
    from whitted.core.integrator.presets import PRESETS
    preview_scene(scene, 32)
    seen = []
    trace = final._trace
    monkeypatch.setattr(final, "_trace", lambda engine, dg, exported, settings:
                        seen.append(settings) or trace(engine, dg, exported, settings))
    final.render(PreviewEngine(32, 32), bpy.context.evaluated_depsgraph_get())
    assert len(seen) == 1
    settings = seen[0]
    assert all(getattr(settings, knob) == value for knob, value in PRESETS["draft"].items())

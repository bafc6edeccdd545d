"""The main job's Blender half: bakes the default example (blend_examples/twisted_bar.blend) with the
installed add-on, headless, and writes into the results folder:

  blender_twisted_bar.blend   the animated file (one shape key per frame, keyed; plays without the add-on)
  blender_twisted_bar.png    the domain with the path, and a strip of rendered frames: the shape manifold's
                            frames above, Blender's per-vertex blend of the same keyframe weights below
  blender_twisted_bar.txt   what was done and measured

    BLENDER_USER_SCRIPTS=DIR blender -b --factory-startup blend_examples/twisted_bar.blend \
        --python-exit-code 1 --python scripts/blender_bake_example.py -- results/
"""

import os
import pathlib
import sys
import tempfile
import time

import addon_utils
import bpy
import numpy as np

out = pathlib.Path(sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else "results").resolve()
out.mkdir(parents=True, exist_ok=True)
FRAMES, SHOWN = 48, 6
PATH = ["Basis", "Twist 270", "Twist Bend", "Bend 90"]

addon_utils.enable("shape_manifold_addon", default_set=True, handle_error=None)
from shape_manifold_addon import api, blender_mesh, core, native, picture  # noqa: E402

ok, where = native.status()
if not ok:
    raise SystemExit(f"the add-on's native module did not load:\n{where}")
obj = bpy.data.objects["Twisted Bar"]
scene = bpy.context.scene
lines = [f"Blender {bpy.app.version_string}, add-on from {os.path.dirname(api.__file__)}",
         f"shape_manifold from {where}",
         f"object '{obj.name}': {len(obj.data.vertices)} vertices, keys "
         f"{', '.join(b.name for b in obj.data.shape_keys.key_blocks)}"]

# -- the ten lines of the README ------------------------------------------------------------------------
started = time.perf_counter()
api.build(obj)                                        # every shape key is a keyframe
api.path_through_keyframes(obj, PATH)                 # the path visits the keyframes in this order
count, start = api.bake(obj, start_frame=1, frame_count=FRAMES, spacing='ARC_LENGTH', set_scene_range=True)
bake_seconds = time.perf_counter() - started
bpy.context.preferences.filepaths.save_version = 0          # no .blend1 backup in results/
bpy.ops.wm.save_as_mainfile(filepath=str(out / "blender_twisted_bar.blend"))
sm = native.module()   # the add-on's bundled package

mode = sm.reconstruction_mode(obj.shape_manifold.reconstruction).name.lower()  # the bake's quality
lines.append(f"baked {count} frames from frame {start} in {bake_seconds:.2f} s ({mode} mode), path "
             f"{' -> '.join(PATH)}, arc-length spacing; keys {api.baked_key_names(obj)[0]} .. "
             f"{api.baked_key_names(obj)[-1]}")

# -- frames to show: the baked ones, and the per-vertex blend of the same weights ------------------------
entry = core.build(obj)
obj.shape_manifold.frame_count, obj.shape_manifold.spacing = FRAMES, 'ARC_LENGTH'   # the bake's one-off settings
weights = core.frames_to_bake(obj, entry)[0].weights
shown = np.linspace(0, count - 1, SHOWN).round().astype(int)
baked = [blender_mesh.key_positions(obj.data.shape_keys.key_blocks[api.baked_key_names(obj)[i]]) for i in shown]
linear = [np.asarray(entry.manifold.reference_for(weights[i])) for i in shown]


def twist_degrees(positions):
    """Turn of the last ring relative to the first about the bar's axis (the bar has 4 vertices a ring)."""
    first, last = positions[:4], positions[-4:]
    axis = last.mean(axis=0) - first.mean(axis=0)
    axis /= np.linalg.norm(axis)
    spoke_a, spoke_b = first[0] - first.mean(axis=0), last[0] - last.mean(axis=0)
    spoke_a -= axis * (spoke_a @ axis)
    spoke_b -= axis * (spoke_b @ axis)
    return float(np.degrees(np.arctan2(axis @ np.cross(spoke_a, spoke_b), spoke_a @ spoke_b)))


def end_size(positions):
    first, last = positions[:4], positions[-4:]
    return float(np.linalg.norm(last - last.mean(0), axis=1).mean() / np.linalg.norm(first - first.mean(0), axis=1).mean())


lines.append("frame  end cross-section size (1 = kept): shape manifold  per-vertex blend")
for i, ours, blend in zip(shown, baked, linear):
    lines.append(f"{start + i:5d}  {end_size(ours):41.3f}  {end_size(blend):16.3f}")

# -- render the frames (Workbench; matplotlib from the vertices if rendering fails) ------------------------
TILE_W, TILE_H = 200, 300
scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = TILE_W, TILE_H, 100
scene.render.image_settings.file_format = 'PNG'
temporary = pathlib.Path(tempfile.mkdtemp(prefix="shape_manifold_render_"))


def read_png(path):
    image = bpy.data.images.load(str(path))
    pixels = np.empty(len(image.pixels), dtype=np.float32)
    image.pixels.foreach_get(pixels)
    array = pixels.reshape(image.size[1], image.size[0], 4)
    bpy.data.images.remove(image)
    return array


def render_with_blender(positions, name):
    """Renders positions through a temporary shape key shown alone; returns (h, w, 4) y-up pixels."""
    block = blender_mesh.ensure_key(obj, "SM render (temporary)")
    blender_mesh.set_key_positions(block, positions)
    obj.active_shape_key_index = obj.data.shape_keys.key_blocks.find(block.name)
    obj.show_only_shape_key = True
    obj.data.update()
    scene.render.filepath = str(temporary / f"{name}.png")
    bpy.ops.render.render(write_still=True)
    return read_png(temporary / f"{name}.png")


def render_with_matplotlib(positions, name):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    corners, sizes = blender_mesh.polygons(obj.data)
    faces = np.split(corners, np.cumsum(sizes)[:-1])
    figure = plt.figure(figsize=(TILE_W / 100, TILE_H / 100), dpi=100)
    axes = figure.add_subplot(projection="3d")
    axes.add_collection3d(Poly3DCollection([positions[f] for f in faces], facecolor="0.7", edgecolor="0.3",
                                           linewidths=0.2))
    everything = np.vstack(baked + linear)
    axes.set_xlim(everything[:, 0].min(), everything[:, 0].max())
    axes.set_ylim(everything[:, 1].min(), everything[:, 1].max())
    axes.set_zlim(everything[:, 2].min(), everything[:, 2].max())
    axes.set_axis_off()
    figure.savefig(temporary / f"{name}.png")
    plt.close(figure)
    return read_png(temporary / f"{name}.png")


renderer = "Workbench"
try:
    tiles = [[render_with_blender(p, f"ours_{i}") for i, p in enumerate(baked)],
             [render_with_blender(p, f"linear_{i}") for i, p in enumerate(linear)]]
except Exception as error:  # no GPU context in this Blender: draw the vertices instead
    print(f"Workbench render failed ({error}); drawing frames with matplotlib")
    renderer = "matplotlib"
    tiles = [[render_with_matplotlib(p, f"ours_{i}") for i, p in enumerate(baked)],
             [render_with_matplotlib(p, f"linear_{i}") for i, p in enumerate(linear)]]
finally:
    render_key = obj.data.shape_keys.key_blocks.get("SM render (temporary)")
    if render_key is not None:
        obj.shape_key_remove(render_key)
    obj.show_only_shape_key = False
lines.append(f"frames drawn with {renderer}")

# -- compose: domain (left), two rows of frames (right), labels ------------------------------------------
LABEL = 22
domain_size = 2 * (TILE_H + LABEL)
domain, _ = core.render_picture(obj, domain_size), None
width, height = domain_size + SHOWN * TILE_W, domain_size
scene_style = native.module().domain_scene
text_color = scene_style.STYLES["labels"].color
canvas = picture.Canvas(width, height, scene_style.BACKGROUND)
canvas.rgb[:, :domain_size] = domain[:, :, :3]
for row, (row_tiles, title) in enumerate(zip(tiles, ("Shape Manifold (baked shape keys)",
                                                      "per-vertex blend of the same weights (Blender's shape-key mix)"))):
    top = height - row * (TILE_H + LABEL)                 # y up: row 0 at the top
    for column, tile in enumerate(row_tiles):
        x0 = domain_size + column * TILE_W
        y0 = top - LABEL - TILE_H
        canvas.rgb[y0:y0 + TILE_H, x0:x0 + TILE_W] = tile[:TILE_H, :TILE_W, :3]
        canvas.text(x0 + 6, y0 + 6, f"frame {start + shown[column]}", text_color)
    canvas.text(domain_size + 8, top - LABEL + 5, title, text_color)
canvas.text(8, height - 20, f"domain of {len(entry.names)} keyframes, path {' > '.join(PATH)}", text_color)
image = bpy.data.images.new("Shape Manifold example", width, height, alpha=True)
image.pixels.foreach_set(canvas.rgba().ravel())
image.filepath_raw = str(out / "blender_twisted_bar.png")
image.file_format = 'PNG'
image.save()
bpy.data.images.remove(image)
(out / "blender_twisted_bar.txt").write_text("\n".join(lines) + "\n")
print("\n".join(lines))
print(f"wrote {out / 'blender_twisted_bar.blend'}, {out / 'blender_twisted_bar.png'}, {out / 'blender_twisted_bar.txt'}")

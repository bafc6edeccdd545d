"""Helpers of the scripts that tests/blender runs inside Blender (blender -b ... --python SCRIPT -- ARGS).

Each script takes `--out FILE` (a JSON file it writes its findings to) and more options of its own, and
checks with assert: an uncaught exception makes Blender exit with code 1 (--python-exit-code 1).
"""

import argparse
import json
import pathlib
import sys

import bpy
import numpy as np

REPOSITORY = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(REPOSITORY / "blend_examples"))

import make_examples  # noqa: E402


def arguments(*extra):
    """Parses the arguments after `--`: --out plus the (name, kwargs) options given."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", required=True)
    for name, options in extra:
        parser.add_argument(name, **options)
    return parser.parse_args(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])


def write_result(path, **values):
    pathlib.Path(path).write_text(json.dumps(values, indent=1, default=float))


def enable_addon():
    import addon_utils
    addon_utils.enable("shape_manifold_addon", default_set=True, handle_error=None)
    import shape_manifold_addon
    return shape_manifold_addon


def new_example(key):
    """An empty file with example `key` (column, twisted_bar, cloth) as the active object."""
    bpy.ops.wm.read_factory_settings(use_empty=True)   # resets the preferences too: enable again
    enable_addon()
    return make_examples.build_example(key)


def key_coordinates(obj, name):
    block = obj.data.shape_keys.key_blocks[name]
    buffer = np.empty(3 * len(block.data), dtype=np.float32)
    block.data.foreach_get("co", buffer)
    return buffer.reshape(-1, 3)


def snapshot(obj):
    """Everything the add-on must leave alone or restore: shape keys (names, values, coordinates,
    relative keys, mute), their animation, the mesh, the modifiers, the add-on settings."""
    mesh = obj.data
    state = {"name": obj.name, "type": obj.type, "mode": obj.mode,
             "vertices": len(mesh.vertices) if obj.type == 'MESH' else 0,
             "location": tuple(obj.location), "modifiers": [m.name for m in obj.modifiers], "show_only": obj.show_only_shape_key,
             "active_key": obj.active_shape_key_index}
    if obj.type == 'MESH':
        positions = np.empty(3 * len(mesh.vertices), dtype=np.float32)
        mesh.vertices.foreach_get("co", positions)
        state["positions"] = positions.tobytes().hex()
        key = mesh.shape_keys
        if key is not None:
            state["keys"] = [(b.name, round(b.value, 7), b.relative_key.name, b.mute,
                              key_coordinates(obj, b.name).tobytes().hex()) for b in key.key_blocks]
            anim = key.animation_data
            fcurves = []
            if anim is not None and anim.action is not None:
                from shape_manifold_addon import animation
                collection = animation.fcurves_of(key)
                fcurves = sorted((f.data_path, [tuple(p.co) for p in f.keyframe_points]) for f in collection or [])
            state["fcurves"] = fcurves
        settings = obj.shape_manifold
        state["settings"] = {
            "keyframes": [(k.name, k.use, tuple(k.point), k.override) for k in settings.keyframes],
            "path": [tuple(p.co) for p in settings.path_points], "closed": settings.path_closed,
            "baked": (settings.baked_start, settings.baked_count),
        }
    return state


def user_keys(obj):
    """(name, value, coordinates) of the shape keys that are not the add-on's."""
    from shape_manifold_addon import baking
    own = baking.own_key_names(obj)
    return [(b.name, b.value, key_coordinates(obj, b.name).copy()) for b in obj.data.shape_keys.key_blocks
            if b.name not in own]


def evaluated(obj, frame):
    """(#V, 3) evaluated positions of obj at a frame (the timeline set there)."""
    bpy.context.scene.frame_set(frame)
    return evaluated_now(obj)


def evaluated_now(obj):
    """(#V, 3) evaluated positions of obj as it shows now, the timeline left where it is."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated_object = obj.evaluated_get(depsgraph)
    mesh = evaluated_object.to_mesh()
    try:
        buffer = np.empty(3 * len(mesh.vertices), dtype=np.float32)
        mesh.vertices.foreach_get("co", buffer)
        return buffer.reshape(-1, 3)
    finally:
        evaluated_object.to_mesh_clear()


def baked_frames(obj):
    """(m, #V, 3) coordinates of the bake keys SM_bake_0001.. in order."""
    names = sorted(b.name for b in obj.data.shape_keys.key_blocks if b.name.startswith("SM_bake_"))
    return np.stack([key_coordinates(obj, name) for name in names]) if names else np.zeros((0, 0, 3))

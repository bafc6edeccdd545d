"""Writes baked frames into Blender: one shape key per frame keyed 0 / 1 / 0, or a PC2 file played by a
Mesh Cache modifier. Touches only the add-on's own keys (SM_bake_*, the preview key), their F-curves
and its own modifier; the user's shape keys and their values never change."""

import os

import bpy
import numpy as np

from . import animation, blender_mesh, pc2


def _remember_active(obj):
    blocks = obj.data.shape_keys.key_blocks if obj.data.shape_keys else None
    index = obj.active_shape_key_index
    return blocks[index].name if blocks and 0 <= index < len(blocks) else None


def _restore_active(obj, name):
    blocks = obj.data.shape_keys.key_blocks if obj.data.shape_keys else None
    if blocks is not None and name is not None and name in blocks:
        obj.active_shape_key_index = blocks.find(name)


def bake_key_names(obj):
    """Names of the add-on's bake keys on the object, in key order."""
    key = obj.data.shape_keys
    return [block.name for block in key.key_blocks if block.name.startswith(blender_mesh.BAKE_PREFIX)] if key else []


def remove_bake(obj):
    """Removes the bake keys with their F-curves and the add-on's Mesh Cache modifier; returns the number
    of keys removed."""
    active = _remember_active(obj)
    removed = 0
    key = obj.data.shape_keys
    if key is not None:
        ours = 'key_blocks["' + blender_mesh.BAKE_PREFIX
        animation.remove_fcurves(key, lambda path: path.startswith(ours))
        for name in bake_key_names(obj):
            obj.shape_key_remove(key.key_blocks[name])
            removed += 1
    modifier = obj.modifiers.get(blender_mesh.CACHE_MODIFIER)
    if modifier is not None:
        obj.modifiers.remove(modifier)
    _restore_active(obj, active)
    return removed


def remove_preview_key(obj):
    """Removes the preview key (the add-on's); returns whether there was one."""
    key = obj.data.shape_keys
    block = key.key_blocks.get(blender_mesh.PREVIEW_KEY) if key else None
    if block is None:
        return False
    active = _remember_active(obj)
    obj.shape_key_remove(block)
    _restore_active(obj, active)
    return True


def write_keys(obj, frames, start_frame, progress=None):
    """One shape key per frame (SM_bake_0001 ...), key i showing alone at start_frame + i.
    frames (m, #V, 3); progress(done) is called as keys are written. Returns the key names."""
    active = _remember_active(obj)
    names = []
    for index, positions in enumerate(frames):
        block = obj.shape_key_add(name=blender_mesh.bake_key_name(index), from_mix=False)
        blender_mesh.set_key_positions(block, positions)
        block.value = 0.0
        names.append(block.name)
        if progress is not None:
            progress(index + 1)
    animation.key_pulses(obj.data.shape_keys, names, [start_frame + i for i in range(len(names))])
    _restore_active(obj, active)
    obj.data.update()
    return names


def resolve_cache_path(filepath):
    """Absolute path of a PC2 file setting (// is relative to the saved .blend)."""
    if filepath.startswith("//") and not bpy.data.filepath:
        raise ValueError("The PC2 path is relative (//) but the .blend has not been saved: save it first "
                         "or give an absolute path")
    path = bpy.path.abspath(filepath)
    folder = os.path.dirname(path) or "."
    if not os.path.isdir(folder):
        raise ValueError(f"The folder of the PC2 file does not exist: {folder}")
    return path


def write_cache(obj, frames, start_frame, filepath):
    """Writes frames to a PC2 file and plays it with a Mesh Cache modifier from start_frame; returns the
    absolute path."""
    path = resolve_cache_path(filepath)
    pc2.write(path, np.asarray(frames), start_frame=0.0, sampling=1.0)
    modifier = obj.modifiers.new(blender_mesh.CACHE_MODIFIER, 'MESH_CACHE')
    modifier.cache_format = 'PC2'
    modifier.filepath = filepath
    modifier.play_mode = 'SCENE'
    modifier.time_mode = 'FRAME'
    modifier.frame_start = float(start_frame)
    modifier.frame_scale = 1.0
    modifier.interpolation = 'LINEAR'
    modifier.deform_mode = 'OVERWRITE'
    obj.data.update()
    return path

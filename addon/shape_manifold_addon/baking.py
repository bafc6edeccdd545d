"""Writes baked frames into Blender: one shape key per frame keyed to show alone at its frame (the first and
the last holding beyond the bake's ends), or a PC2 file played by a Mesh Cache modifier. Touches only the
add-on's own keys, their F-curves and its own modifier; the user's shape keys and their values never
change. The add-on's keys are the ones it recorded when it added them (Object.shape_manifold.bake_keys and
.preview_key), never recognised by their names."""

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
    """Names of the add-on's bake keys on the object (those the last bake recorded and still there), in key order."""
    key = obj.data.shape_keys
    recorded = {item.name for item in obj.shape_manifold.bake_keys}
    return [block.name for block in key.key_blocks if block.name in recorded] if key else []


def preview_block(obj):
    """The add-on's preview shape key, or None."""
    key = obj.data.shape_keys
    name = obj.shape_manifold.preview_key
    return key.key_blocks.get(name) if key is not None and name else None


def own_key_names(obj):
    """Names of every shape key the add-on wrote on the object (bake and preview): never keyframes."""
    preview = preview_block(obj)
    return set(bake_key_names(obj)) | ({preview.name} if preview is not None else set())


def ensure_preview_block(obj):
    """The add-on's preview shape key, added from the Basis (and recorded) if it has none."""
    block = preview_block(obj)
    if block is None:
        block = obj.shape_key_add(name=blender_mesh.PREVIEW_KEY, from_mix=False)
        obj.shape_manifold.preview_key = block.name
    return block


def remove_bake(obj):
    """Removes the bake keys with their F-curves and the add-on's Mesh Cache modifier; returns the number
    of keys removed."""
    active = _remember_active(obj)
    names = bake_key_names(obj)
    key = obj.data.shape_keys
    if key is not None and obj.shape_manifold.bake_keys:
        # Also the F-curves of bake keys deleted by hand: Blender keeps a deleted key's F-curve.
        ours = {animation.value_path(item.name) for item in obj.shape_manifold.bake_keys}
        animation.remove_fcurves(key, lambda path: path in ours)
        _remove_bake_action(obj)
        for name in names:
            obj.shape_key_remove(key.key_blocks[name])
    obj.shape_manifold.bake_keys.clear()
    modifier = obj.modifiers.get(blender_mesh.CACHE_MODIFIER)
    if modifier is not None:
        obj.modifiers.remove(modifier)
    _restore_active(obj, active)
    return len(names)


def keys_adding_to_bake(obj, frames):
    """What of the user's shape keys adds to a shape-key bake over `frames` (a range) as Blender blends
    relative keys: a message naming each key that is not muted and has a value other than 0, a driver or a
    value its animation takes off 0 on one of the frames (the bake then plays off by them), or None."""
    key = obj.data.shape_keys
    if key is None or not key.use_relative:
        return None
    own = own_key_names(obj)
    anim = key.animation_data
    driven = {driver.data_path for driver in anim.drivers if not driver.mute} if anim else set()
    animated = {fcurve.data_path for fcurve in (animation.fcurves_of(key) or ())
                if not fcurve.mute and any(fcurve.evaluate(frame) != 0.0 for frame in frames)}
    for track in (anim.nla_tracks if anim else ()):
        for strip in track.strips:
            if not (track.mute or strip.mute) and strip.action is not None:
                animated |= {fcurve.data_path for fcurve in getattr(strip.action, "fcurves", ()) if not fcurve.mute}
    adding = []
    for block in key.key_blocks:
        if block == key.reference_key or block.mute or block.name in own:
            continue
        path = animation.value_path(block.name)
        reason = ("driven" if path in driven else "animated" if path in animated
                  else f"value {block.value:.2f}" if block.value != 0.0 else None)
        if reason:
            adding.append(f"'{block.name}' ({reason})")
    if not adding:
        return None
    return (f"other shape keys add to the baked frames where they are not 0: {', '.join(adding)}; mute them (or "
            "set them, their drivers or their animation to 0) to play the bake as baked")


def _editable(obj):
    """Whether the object and its mesh are this file's own (not linked from a library, where a write is not saved)."""
    return obj.library is None and obj.data.library is None


def _shown_alone(obj, block):
    """Whether Shape Key Lock shows `block` alone on the object."""
    blocks = obj.data.shape_keys.key_blocks
    index = obj.active_shape_key_index
    return obj.show_only_shape_key and 0 <= index < len(blocks) and blocks[index] == block


def pin_preview(obj):
    """Shows the preview key alone (Shape Key Lock on it): a preview adds to none of the other keys, the
    artist's or a bake's, whatever their values. The lock and active key it replaces are kept on the object
    and given back by release_previews(). Nothing changes where the preview shows alone already (pinned
    before, or by the path editor, which gives back its own)."""
    block = preview_block(obj)
    if block is None or _shown_alone(obj, block):
        return
    settings = obj.shape_manifold
    if not settings.preview_pinned:   # pinned already: the lock is the add-on's, what it replaced is kept
        settings.pinned_over_lock, settings.pinned_over_key = obj.show_only_shape_key, _remember_active(obj) or ""
        settings.preview_pinned = True
    obj.active_shape_key_index = obj.data.shape_keys.key_blocks.find(block.name)
    obj.show_only_shape_key = True


def release_previews(objects, saving=False):
    """Gives the objects whose preview pin_preview() pinned their Shape Key Lock and active key back, so that
    they show their own keys and bake again (the timeline moved, a file is written, Edit Mode); a preview key
    left at a value other than 0 (files of earlier versions, where previews were shown by their value) goes
    to 0. saving also unpins the path editor's pin, so that no file holds a pinned preview. Returns
    [(object name, preview value or None, pin or None)] for repin_previews(). Writes outside the add-on's
    own writes: the keyframes are then read again (cheaply; the manifold stays)."""
    released = []
    for obj in objects:
        if obj.type != 'MESH' or not _editable(obj):
            continue
        settings = obj.shape_manifold
        block = preview_block(obj)
        if block is None:
            continue
        pin = None
        if settings.preview_pinned and not _shown_alone(obj, block) and obj.show_only_shape_key:
            obj.show_only_shape_key = settings.pinned_over_lock   # the artist chose another key: the lock goes back
        elif (settings.preview_pinned or saving) and _shown_alone(obj, block):
            pin = ((settings.pinned_over_lock, settings.pinned_over_key, settings.preview_pinned)
                   if settings.preview_pinned else (*_display_under_editor(obj), False))
            obj.show_only_shape_key = pin[0]
            _restore_active(obj, pin[1] or None)
        if settings.preview_pinned:
            settings.preview_pinned = False
        value = block.value if block.value != 0.0 else None
        if value is not None:
            block.value = 0.0
        if pin is not None or value is not None:
            released.append((obj.name, value, pin))
    return released


def _display_under_editor(obj):
    """(Shape Key Lock, active key name) the path editor, if it runs on obj, gives back when it ends: what a
    file saved while it runs holds; else (False, None)."""
    from .session import session
    state = session.editor_state
    return state.display_before if state is not None and state.object_name == obj.name else (False, None)


def released_previews(objects):
    """The objects among `objects` whose preview key no longer shows (released, or never pinned) and can go
    (_removable())."""
    def gone(obj):
        block = preview_block(obj)
        return block is not None and not _shown_alone(obj, block) and _removable(obj, block)
    return [obj for obj in objects if obj.type == 'MESH' and _editable(obj) and gone(obj)]


def remove_previews(objects):
    """Removes the preview key of each object (released_previews())."""
    for obj in objects:
        _remove_preview_block(obj, preview_block(obj))


def _removable(obj, block):
    """Whether the preview key can go without touching anything else: the object is in Object Mode (Edit
    Mode holds the keys in its own copy) and no other key is relative to it."""
    return obj.mode == 'OBJECT' and not any(other.relative_key == block and other != block
                                            for other in obj.data.shape_keys.key_blocks)


def _remove_preview_block(obj, block):
    active = _remember_active(obj)
    obj.shape_key_remove(block)
    obj.shape_manifold.preview_key = ""
    _restore_active(obj, active)


def remove_previews_for_saving(objects):
    """A file is written: each object's preview is released (release_previews(saving=True)) and its key
    removed where _removable(), so that the file holds no preview key. Returns what restore_previews() needs
    to show the previews again in the open file."""
    released = {name: (value, pin) for name, value, pin in release_previews(objects, saving=True)}
    removed = []
    for obj in objects:
        block = preview_block(obj) if obj.type == 'MESH' and _editable(obj) else None
        if block is None:
            continue
        value, pin = released.pop(obj.name, (None, None))
        kept = None
        if _removable(obj, block):
            kept = (block.name, blender_mesh.key_positions(block))
            _remove_preview_block(obj, block)
        if kept is not None or value is not None or pin is not None:
            removed.append((obj.name, kept, value, pin))
    return removed


def restore_previews(removed):
    """Adds back and shows the previews that remove_previews_for_saving() took out, as they were."""
    for name, kept, _value, _pin in removed:
        obj = bpy.data.objects.get(name)
        if kept is None or obj is None or obj.type != 'MESH' or preview_block(obj) is not None:
            continue
        active = _remember_active(obj)
        block = obj.shape_key_add(name=kept[0], from_mix=False)
        blender_mesh.set_key_positions(block, kept[1])
        obj.shape_manifold.preview_key = block.name
        _restore_active(obj, active)
    repin_previews([(name, value, pin) for name, _kept, value, pin in removed])


def repin_previews(released):
    """Shows the previews that release_previews() released as they were."""
    for name, value, pin in released:
        obj = bpy.data.objects.get(name)
        block = preview_block(obj) if obj is not None and obj.type == 'MESH' else None
        if block is None:
            continue
        if value is not None:
            block.value = value
        if pin is not None:
            blocks = obj.data.shape_keys.key_blocks
            obj.active_shape_key_index = blocks.find(block.name)
            obj.show_only_shape_key = True
            obj.shape_manifold.preview_pinned = pin[2]


def _remove_bake_action(obj):
    """Unassigns and removes the action a bake created (bake_action) once it animates nothing."""
    key = obj.data.shape_keys
    name, obj.shape_manifold.bake_action = obj.shape_manifold.bake_action, ""
    action = key.animation_data.action if key.animation_data else None
    if not name or action is None or action.name != name or animation.fcurves_of(key):
        return
    key.animation_data.action = None
    if action.users == 0:
        bpy.data.actions.remove(action)


def remove_preview_key(obj):
    """Removes the add-on's preview key (giving back what its pin replaced); returns whether there was one."""
    from .session import session
    session.drop_position_previews()   # a slider preview still solving must not bring it back
    release_previews([obj])
    block = preview_block(obj)
    obj.shape_manifold.preview_key = ""
    if block is None:
        return False
    _remove_preview_block(obj, block)
    return True


def write_keys(obj, frames, start_frame, progress=None):
    """One shape key per frame (SM_bake_0001 ...), key i showing alone at start_frame + i.
    frames (m, #V, 3); progress(done) is called as keys are written. Returns the key names."""
    active = _remember_active(obj)
    names = []
    recorded = obj.shape_manifold.bake_keys
    for index, positions in enumerate(frames):
        block = obj.shape_key_add(name=blender_mesh.bake_key_name(index), from_mix=False)
        blender_mesh.set_key_positions(block, positions)
        block.value = 0.0
        names.append(block.name)
        recorded.add().name = block.name
        if progress is not None:
            progress(index + 1)
    key = obj.data.shape_keys
    had_action = key.animation_data is not None and key.animation_data.action is not None
    animation.key_pulses(key, names, [start_frame + i for i in range(len(names))])
    if not had_action:
        obj.shape_manifold.bake_action = key.animation_data.action.name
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
    if os.path.exists(path) and not os.path.isfile(path):
        raise ValueError(f"The PC2 path is not a file: {path}")
    return path


def write_cache_file(frames, filepath):
    """Writes frames to the PC2 file of a setting, in full or not at all (a temporary file beside it takes
    the frames, then replaces it): a failed write leaves an earlier cache as it was. Returns the absolute
    path; raises OSError or ValueError."""
    path = resolve_cache_path(filepath)
    partial = f"{path}.partial"
    try:
        pc2.write(partial, np.asarray(frames), start_frame=0.0, sampling=1.0)
        os.replace(partial, path)
    except BaseException:
        if os.path.exists(partial):
            os.remove(partial)
        raise
    return path


def add_cache_modifier(obj, start_frame, filepath):
    """Plays the PC2 file of a setting with the add-on's Mesh Cache modifier from start_frame."""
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

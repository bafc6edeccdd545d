"""A small Python API for scripts (blender -b), on top of what the operators do:

    from shape_manifold_addon import api
    api.build(obj)                                   # keyframes: all shape keys, or api.set_keyframes(obj, names)
    api.path_through_keyframes(obj, ["Basis", "Bend", "Twist"])   # or api.set_path(obj, [(x, y), ...])
    api.bake(obj, start_frame=1, frame_count=48)     # one shape key per frame, keyed

Errors raise ShapeManifoldError with the message the panel would show. (Installed as a 4.2+ extension the
package is bl_ext.<repository>.shape_manifold_addon instead.)
"""

import math
import numbers
import warnings

import numpy as np

from . import baking, core

ShapeManifoldError = core.UserError

_BAKE_SETTINGS = ("start_frame", "frame_count", "frames_per_segment", "frame_mode", "frame_range", "spacing",
                  "ease_ends", "key_speed", "reconstruction", "output", "cache_filepath", "set_scene_range")
_BUILD_SETTINGS = ("layout_method", "neighbours", "relax_layout", "interpolation", "progressive_steps",
                   "domain_tessellation")


def _checked(obj, names, values):
    """{setting: value} of the given (not None) values, each checked against its property before anything
    changes: TypeError for an unknown setting, ShapeManifoldError for a value it does not take."""
    properties = obj.shape_manifold.bl_rna.properties
    checked = {}
    for name, value in values.items():
        if name not in names:
            raise TypeError(f"unknown setting {name!r}; expected one of {', '.join(names)}")
        if value is None:
            continue
        prop = properties[name]
        if prop.type == 'ENUM':
            allowed = [item.identifier for item in prop.enum_items]
            if value not in allowed:
                raise ShapeManifoldError(f"{name} must be one of {', '.join(allowed)}, got {value!r}")
        elif prop.type in ('INT', 'FLOAT'):
            # numpy's numbers (a count read from an array) are numbers too; a bool is not one.
            number = value if isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)) else None
            if number is None or not math.isfinite(number) or not prop.hard_min <= number <= prop.hard_max:
                raise ShapeManifoldError(f"{name} must be a number in [{prop.hard_min:g}, {prop.hard_max:g}], "
                                         f"got {value!r}")
            if prop.type == 'INT' and number != int(number):
                raise ShapeManifoldError(f"{name} must be a whole number, got {value!r}")
        elif prop.type == 'BOOLEAN' and not isinstance(value, (bool, np.bool_)):
            raise ShapeManifoldError(f"{name} must be True or False, got {value!r} ({type(value).__name__})")
        elif prop.type == 'STRING' and not isinstance(value, str):
            raise ShapeManifoldError(f"{name} must be a string, got {value!r}")
        checked[name] = {'INT': int, 'FLOAT': float, 'BOOLEAN': bool}.get(prop.type, lambda kept: kept)(value)
    return checked


def _apply(obj, values):
    for name, value in values.items():
        setattr(obj.shape_manifold, name, value)


def set_keyframes(obj, names):
    """Chooses the named shape keys (the Basis may be one) as keyframes."""
    core.set_keyframes(obj, list(names))


def build(obj, **settings):
    """Builds the manifold (settings: layout_method 'LLE'|'ISOMAP'|'LTSA', neighbours, relax_layout, interpolation
    'EXACT'|'PROGRESSIVE', progressive_steps, domain_tessellation). Returns {keyframe name: (x, y)}."""
    core.check_object(obj)
    _apply(obj, _checked(obj, _BUILD_SETTINGS, settings))
    entry = core.build(obj)
    for warning in core.topology_warnings(entry):
        warnings.warn(warning, stacklevel=2)
    return _points_of(entry)


def _points_of(entry):
    """{chosen keyframe name: (x, y)}: a copy of a key at the point of the key it copies."""
    return {name: tuple(map(float, entry.keyframe_points[entry.names.index(entry.keyframe_of(name))]))
            for name in entry.chosen}


def keyframe_points(obj):
    """{keyframe name: (x, y)} of the built manifold (building it if needed)."""
    entry = core.build(obj)
    return _points_of(entry)


def set_path(obj, points, closed=False):
    """Sets the path through (x, y) domain points."""
    core.check_object(obj)
    core.set_path(obj, np.asarray(points, dtype=np.float64), closed)


def path_through_keyframes(obj, names=None, closed=False):
    """Sets the path through the named keyframes in the order given (default: all): each in-between blends
    only the two keys around it and their neighbours in that order."""
    core.check_object(obj)
    core.path_through_keyframes(obj, names, closed)


def set_key_frames(obj, frames):
    """Sets the frame of each key of the path through keyframes, in order (a closed path's list one longer:
    the frame it is back at its first key), for bake(frame_mode='KEY_FRAMES'): a frame at every frame from
    the first key's, the motion timed by them. Raises ShapeManifoldError without such a path, for another
    number of frames or frames that do not increase."""
    core.check_object(obj)
    core.set_key_frames(obj, frames)


def preview(obj, position):
    """Shows the shape at a path position in [0, 1] through the preview shape key."""
    core.check_object(obj)
    if isinstance(position, bool) or not isinstance(position, (int, float)) or not 0.0 <= position <= 1.0:
        raise ShapeManifoldError(f"position must be a number in [0, 1], got {position!r}")
    core.preview_position(obj, position)
    core.set_path_position_quietly(obj, position)


def sample(obj, points):
    """(m, #V, 3) frames at (m, 2) domain points with the bake's solver; writes nothing."""
    core.check_object(obj)
    entry = core.build(obj)
    sampling = core.native.module().sampling
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return core.sample_frames(entry, sampling.PathFrames(sampling.point_weights(entry.manifold, points), points))


def bake(obj, **settings):
    """Bakes the path (settings: start_frame, frame_count, frames_per_segment, frame_mode 'COUNT'|'PER_SEGMENT'|
    'KEY_FRAMES' (each key at its frame, set_key_frames()),
    frame_range 'CUSTOM'|'SCENE', spacing 'PARAMETER'|'ARC_LENGTH'|'SHAPE_CHANGE', ease_ends (an open path starts
    and stops at rest), key_speed 'AUTO'|'EVEN'|'SLOW' (through the keys of a path through keyframes: even on a
    closed one by default), reconstruction 'AUTO'|'ACCURATE'|'FAST',
    output 'SHAPE_KEYS'|'PC2', cache_filepath, set_scene_range). The settings hold for this bake only: the
    object's own stay as they were. Returns (frame count, start frame)."""
    core.check_object(obj)
    one_off = _checked(obj, _BAKE_SETTINGS, settings)
    kept = {name: getattr(obj.shape_manifold, name) for name in one_off}
    _apply(obj, one_off)
    try:
        count, start, _ = core.bake(obj)
        entry = core.build(obj)   # the bake's manifold, before its options are restored
        outside = entry.samples_outside
        missed = core.missed_keys_warning(core.keyframe_sequence(obj, entry), core.frames_to_bake(obj, entry)[0].weights,
                                          obj.shape_manifold.spacing, entry.names)
        adding = (baking.keys_adding_to_bake(obj, range(start, start + count))
                  if obj.shape_manifold.output == 'SHAPE_KEYS' else None)
        loops = settings.get("ease_ends") and obj.shape_manifold.path_closed
        keyless = settings.get("key_speed") not in (None, 'AUTO') and not len(obj.shape_manifold.path_keys)
        mode = obj.shape_manifold.frame_mode   # the frame mode that leaves a spacing given no effect, or None
        unspaced = mode if settings.get("spacing", 'PARAMETER') != 'PARAMETER' and mode != 'COUNT' else None
    finally:
        _apply(obj, kept)
    if outside:
        warnings.warn(f"{outside} of {count} frames lie outside the domain and show the shape at its nearest outline "
                      "point: keep the path inside, or use path_through_keyframes()", stacklevel=2)
    if loops:
        warnings.warn("ease_ends has no effect on a closed path: it loops and has no ends", stacklevel=2)
    if keyless:
        warnings.warn(f"key_speed {settings['key_speed']!r} has no effect on a free path: it is about a path through "
                      "keyframes' keys", stacklevel=2)
    if unspaced:
        how = ("every segment gets frames_per_segment frames, in equal steps" if unspaced == 'PER_SEGMENT' else
               "a frame at every frame, timed by the keys' frames")
        warnings.warn(f"spacing {settings['spacing']!r} has no effect with frame_mode {unspaced!r}: {how}", stacklevel=2)
    for warning in (missed, adding):
        if warning:
            warnings.warn(warning[0].upper() + warning[1:], stacklevel=2)
    return count, start


def clear_bake(obj):
    """Removes the baked keys (or the PC2 modifier) and the preview key; returns how many baked keys were removed."""
    return core.clear_bake(obj)


def baked_key_names(obj):
    from . import baking
    return baking.bake_key_names(obj)


def save_domain_picture(obj, filepath, size=512):
    """Writes the domain with the path as a PNG."""
    core.check_object(obj)
    return core.save_picture(obj, filepath, size)

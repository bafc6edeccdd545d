"""F-curves of shape-key values across Blender versions.

Up to 4.3 an Action holds its F-curves directly (Action.fcurves); from 4.4 actions are layered (F-curves
live in a channel bag per slot) and 5.0 removes Action.fcurves. keyframe_insert() creates whatever is
needed in every version, so it creates the F-curve; the points are then written in bulk
(keyframe_points.add + foreach_set). An action assigned without a slot (4.4+) animates nothing; before
keying, the shape keys get the action's first slot suitable for them, or a new one.
"""

import numpy as np

GROUP = "Shape Manifold"
# FCurve keyframe interpolation as foreach_set takes it (the enum's value: CONSTANT 0, LINEAR 1, BEZIER 2).
LINEAR = 1


def value_path(key_name):
    """RNA path of a shape key's value on its Key datablock, the name escaped as Blender writes it in paths
    (a backslash or a double quote behind a backslash)."""
    escaped = key_name.replace("\\", "\\\\").replace('"', '\\"')
    return f'key_blocks["{escaped}"].value'


def fcurves_of(id_data):
    """The F-curve collection animating `id_data` (None without an action)."""
    anim = id_data.animation_data
    if anim is None or anim.action is None:
        return None
    action = anim.action
    slot = getattr(anim, "action_slot", None)  # 4.4+: layered actions
    if slot is not None:
        try:
            from bpy_extras import anim_utils
            channelbag = anim_utils.action_get_channelbag_for_slot(action, slot)
        except (ImportError, AttributeError):
            channelbag = None
        if channelbag is not None:
            return channelbag.fcurves
    return getattr(action, "fcurves", None)


def ensure_slot(id_data):
    """4.4+: gives `id_data`'s assigned action a slot when it has none (the first suitable one, else a new
    slot for `id_data`'s type), so that keys inserted into it animate `id_data`. Nothing before 4.4."""
    anim = id_data.animation_data
    if anim is None or anim.action is None or not hasattr(anim, "action_slot") or anim.action_slot is not None:
        return
    suitable = list(getattr(anim, "action_suitable_slots", ()))
    anim.action_slot = suitable[0] if suitable else anim.action.slots.new(id_type=id_data.id_type, name=id_data.name)


def remove_fcurves(id_data, predicate):
    """Removes the F-curves whose data_path satisfies `predicate`; returns how many."""
    fcurves = fcurves_of(id_data)
    if fcurves is None:
        return 0
    doomed = [fcurve for fcurve in fcurves if predicate(fcurve.data_path)]
    for fcurve in doomed:
        fcurves.remove(fcurve)
    return len(doomed)


def key_pulses(key, names, frames):
    """Keys each named shape key 0 / 1 / 0 at frame - 1, frame, frame + 1 with LINEAR interpolation, so
    that key i shows alone (value 1) at frames[i]; the first key has no 0 before its frame and the last
    none after it, so that before and after the frames the first and the last hold (an F-curve keeps its
    end values), as an animation holds its first and last pose. The keys are new: an F-curve already on
    one's path is what a deleted key of that name left (Blender keeps it) and is replaced."""
    blocks = key.key_blocks
    ensure_slot(key)
    leftovers = {value_path(name) for name in names}
    remove_fcurves(key, lambda path: path in leftovers)
    for name, frame in zip(names, frames):
        block = blocks[name]
        block.value = 0.0
        block.keyframe_insert("value", frame=float(frame), group=GROUP)
    fcurves = fcurves_of(key)
    if fcurves is None:
        raise RuntimeError("keyframe_insert did not create an action on the shape keys")
    last = len(names) - 1
    for index, (name, frame) in enumerate(zip(names, frames)):
        fcurve = fcurves.find(value_path(name))
        if fcurve is None:
            raise RuntimeError(f"no F-curve for shape key {name!r} after keyframe_insert")
        frame = float(frame)
        before, after = [(frame - 1.0, 0.0)] if index > 0 else [], [(frame + 1.0, 0.0)] if index < last else []
        pulse = before + [(frame, 1.0)] + after
        points = fcurve.keyframe_points
        points.add(len(pulse) - len(points))
        points.foreach_set("co", np.array(pulse, dtype=np.float32).ravel())
        points.foreach_set("interpolation", np.full(len(pulse), LINEAR, dtype=np.int32))
        fcurve.update()

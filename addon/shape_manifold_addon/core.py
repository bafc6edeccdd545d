"""What the operators and the Python API do, as plain functions of an object: check the input, move
Blender data to numpy, call the shape_manifold package, and write results back.

Each object's keyframes are read once and its manifold built once per distinct input, both kept in the
session's registry (session.py; never saved, never holding Blender data): a manifold is used only while
the settings and the keyframes it was built from are unchanged, so after an undo, a reload or an edit it
is rebuilt on demand.
"""

import hashlib

import bpy
import numpy as np

from . import bake_job, blender_mesh, keyframe_input, native, picture
from .errors import UserError
from .session import session

PICTURE_SIZE = 256       # pixels of a new panel picture, until the panel reports its size on screen
PICTURE_MIN_SIZE, PICTURE_MAX_SIZE = 128, 1024
PICTURE_SIZE_STEP = 12   # pixels of difference from the size on screen that make it worth a redraw
POSITION_PREVIEW_POLL_SECONDS = 0.02   # how often a solved Path Position preview is looked for


class Entry:
    """A built manifold with what the UI needs of it."""

    def __init__(self, manifold, keyframes, settings_key, reconstruction):
        self.manifold = manifold
        self.names = list(keyframes.names)     # the manifold's keyframes, of distinct shapes
        self.chosen = list(keyframes.chosen)   # every chosen shape key, in key order
        self.twins = dict(keyframes.twins)     # {chosen key: the keyframe it is a copy of}
        self.settings_key = settings_key
        self.data_key = keyframes.digest   # the keyframes it was built from (keyframe_input.Keyframes)
        self.vertex_count = keyframes.vertex_count
        self.reconstruction = reconstruction   # the Quality setting its solver follows
        domain = manifold.domain
        self.outline = np.asarray(domain.outline(), dtype=np.float64)
        self.tessellation_points = np.asarray(domain.tessellation_points, dtype=np.float64)
        self.tessellation_triangles = np.asarray(domain.tessellation_triangles, dtype=np.int64)
        self.keyframe_points = np.asarray(manifold.keyframe_points, dtype=np.float64)
        self.control_triangles = np.asarray(manifold.control_triangles, dtype=np.int64)
        self.frame_points = None
        self.samples_outside = 0   # frames of the last free path sampled outside the domain (shown at its outline)
        self.path_outside = False  # the drawn free path leaves the domain
        self.picture_icon = 0
        self.picture_name = None
        self.picture_size = PICTURE_SIZE  # pixels of the panel picture, drawn 1:1 so its labels keep their size
        self.picture_resizing = False     # a redraw at the panel's size is on its way (fit_picture)
        self.message = ""

    def keyframe_of(self, name):
        """The keyframe a chosen shape key stands for: itself, or the key it is a copy of."""
        return self.twins.get(name, name)

    def labels(self):
        """The keyframes' names as the domain shows them: with their copies' ('Basis = Rest')."""
        return [" = ".join([name, *(copy for copy, twin in self.twins.items() if twin == name)]) for name in self.names]


# -- the picture collection (bpy.utils.previews), created at registration --------------------------

def register_previews():
    try:
        import bpy.utils.previews
        session.previews = bpy.utils.previews.new()
    except Exception:  # previews are a UI nicety; a Blender without them still bakes
        session.previews = None


def unregister_previews():
    session.clear()
    if session.position_previews is not None:
        session.position_previews.stop()
        session.position_previews = None
    if session.previews is not None:
        import bpy.utils.previews
        bpy.utils.previews.remove(session.previews)
    session.previews = None


def picture_preview(obj):
    """The panel picture's ImagePreview of the object (None without one)."""
    entry = session.entries.get(obj.name)
    if entry is None or entry.picture_name is None or session.previews is None:
        return None
    return session.previews.get(entry.picture_name)


# -- input checks ----------------------------------------------------------------------------------

def settings_of(obj):
    return obj.shape_manifold


def check_object(obj, require_keys=True):
    """Raises UserError unless obj is a mesh in Object Mode (with shape keys when require_keys)."""
    if obj is None:
        raise UserError("No active object: select a mesh with shape keys")
    if obj.type != 'MESH':
        raise UserError(f"'{obj.name}' is a {obj.type.lower()} object, not a mesh: select a mesh with shape keys")
    if obj.mode == 'EDIT':
        raise UserError(f"'{obj.name}' is in Edit Mode: switch to Object Mode (shape keys are read there)")
    if require_keys and (obj.data.shape_keys is None or len(obj.data.shape_keys.key_blocks) == 0):
        raise UserError(f"'{obj.name}' has no shape keys: add at least 3 (the Basis counts), one per pose")


def candidate_keys(obj):
    """Names of the object's shape keys that may be keyframes (not the add-on's own), in key order."""
    key = obj.data.shape_keys
    from . import baking
    own = baking.own_key_names(obj)
    return [block.name for block in key.key_blocks if block.name not in own] if key else []


def keyframes_in_sync(obj):
    """Whether the keyframe list matches the object's shape keys (cheap: for drawing)."""
    return [item.name for item in settings_of(obj).keyframes] == candidate_keys(obj)


def _renamed(settings, names):
    """{new name: old name} of the shape keys `names` (key order) renamed since the keyframe list was
    filled: a new name where the list had a name that is gone, at the same place in the key order."""
    listed = [item.name for item in settings.keyframes]
    known, present = set(listed), set(names)
    return {name: listed[index] for index, name in enumerate(names)
            if name not in known and index < len(listed) and listed[index] not in present}


def _choices(settings, names):
    """{name: (use, point, has_point, override)} for the shape keys `names` (key order) from the keyframe
    list: a key keeps its entry; a renamed key (_renamed()) keeps its old name's; a new key starts chosen
    only while the list has never been filled (every key a keyframe), else not, so that adding or
    renaming a key never changes the keyframes by itself."""
    entries = {item.name: (item.use, tuple(item.point), item.has_point, item.override) for item in settings.keyframes}
    renamed = _renamed(settings, names)
    unlisted = (not settings.keyframes, (0.0, 0.0), False, False)
    return {name: entries.get(name) or entries.get(renamed.get(name), unlisted) for name in names}


def _fingerprint(obj, name):
    """Digest of shape key `name`'s stored coordinates."""
    block = obj.data.shape_keys.key_blocks[name]
    coordinates = np.empty(3 * len(block.data), dtype=np.float32)
    block.data.foreach_get("co", coordinates)
    return hashlib.sha1(coordinates.tobytes()).hexdigest()


def _path_renames(obj, names):
    """{old name: new name} that a path through keyframes follows: the keyframe list's renames (_renamed())
    of keys that still hold the coordinates they had when the path was made, since a key removed and
    another added in its place look like a rename to the list."""
    settings = settings_of(obj)
    fingerprints = {item.name: item.fingerprint for item in settings.path_keys}
    return {old: new for new, old in _renamed(settings, names).items()
            if fingerprints.get(old) and fingerprints[old] == _fingerprint(obj, new)}


def path_visits(obj):
    """The keyframes a path through keyframes visits, in order, under the names sync_keyframes() gives
    them (before it runs: building reads the settings before it may change them)."""
    renames = _path_renames(obj, candidate_keys(obj))
    return [renames.get(item.name, item.name) for item in settings_of(obj).path_keys]


def _listed_items(obj):
    """{name: keyframe list item}, a renamed key's item under its new name, as sync_keyframes() will list it."""
    settings = settings_of(obj)
    new_names = {old: new for new, old in _renamed(settings, candidate_keys(obj)).items()}
    return {new_names.get(item.name, item.name): item for item in settings.keyframes}


def sync_keyframes(obj):
    """Makes the keyframe list match the shape keys, keeping each kept (or renamed) key's choice, point and
    override (_choices()); a path through keyframes follows the same renames. Returns whether anything
    changed."""
    settings = settings_of(obj)
    names = candidate_keys(obj)
    if [item.name for item in settings.keyframes] == names:
        return False
    choices = _choices(settings, names)
    renames = _path_renames(obj, names)
    for visit in settings.path_keys:
        visit.name = renames.get(visit.name, visit.name)
    settings.keyframes.clear()
    for name in names:
        item = settings.keyframes.add()
        item.name = name
        item.use, item.point, item.has_point, item.override = choices[name]
    settings.active_keyframe = min(settings.active_keyframe, max(len(names) - 1, 0))
    return True


def chosen_keyframes(obj):
    """Names of the chosen keyframes in key order (every candidate while the list has never been filled)."""
    settings = settings_of(obj)
    names = candidate_keys(obj)
    choices = _choices(settings, names)
    return [name for name in names if choices[name][0]]


def set_keyframes(obj, names):
    """Chooses exactly `names` (shape key names) as keyframes."""
    check_object(obj)
    missing = [name for name in names if name not in obj.data.shape_keys.key_blocks]
    if missing:
        raise UserError(f"'{obj.name}' has no shape key named {', '.join(repr(n) for n in missing)}")
    keyframe_input.require_enough(names)
    sync_keyframes(obj)
    wanted = set(names)
    for item in settings_of(obj).keyframes:
        item.use = item.name in wanted


# -- building ---------------------------------------------------------------------------------------

def _settings_key(obj, names):
    settings = settings_of(obj)
    overrides = tuple((name, round(item.point[0], 12), round(item.point[1], 12))
                      for name, item in _listed_items(obj).items() if item.override and name in names)
    return (tuple(names), settings.layout_method, _layout_order(obj, names), settings.neighbours,
            settings.relax_layout, settings.interpolation, settings.progressive_steps, settings.domain_tessellation,
            overrides, len(obj.data.vertices))


def _layout_order(obj, names, twins=None):
    """(order, closed) of a Keyframe Order layout of keyframes `names`: the path's keyframes (a copy of a key
    standing for it, twins) when it visits each keyframe once, else the list order; () for the other layouts."""
    settings = settings_of(obj)
    if settings.layout_method != 'SEQUENCE':
        return ()
    visits = [(twins or {}).get(name, name) for name in path_visits(obj)]
    order = visits if sorted(visits) == sorted(names) else list(names)
    return tuple(names.index(name) for name in order), settings.path_closed


def _options(sm, obj, names, twins=None):
    method = {'LLE': sm.LayoutMethod.LLE, 'ISOMAP': sm.LayoutMethod.Isomap, 'LTSA': sm.LayoutMethod.LTSA,
              'SEQUENCE': sm.LayoutMethod.Sequence}
    interpolation = {'EXACT': sm.InterpolationMode.Exact, 'PROGRESSIVE': sm.InterpolationMode.Progressive}
    settings = settings_of(obj)
    order, closed = _layout_order(obj, names, twins) or ((), False)
    return sm.ShapeManifoldOptions(
        layout=sm.LayoutOptions(method=method[settings.layout_method], neighbours=settings.neighbours,
                                order=list(order), closed=closed),
        relax_layout=settings.relax_layout,
        surface=sm.LoopSurfaceOptions(interpolation=interpolation[settings.interpolation],
                                      progressive_steps=settings.progressive_steps),
        reconstruction=_reconstruction_options(sm, settings),
        domain_tessellation=settings.domain_tessellation)


def _reconstruction_options(sm, settings):
    return sm.ReconstructionOptions(mode=sm.reconstruction_mode(settings.reconstruction))


def read_keyframes(obj, names):
    """The object's keyframes `names` (keyframe_input.Keyframes): as last read while Blender reported no
    change to them, else read and checked now (raises UserError)."""
    keyframes = session.current_keyframes(obj, names)
    if keyframes is None:
        keyframes = keyframe_input.read(_native(), obj, names)
        session.keyframes[obj.name] = keyframes
    return keyframes


def _given_points(obj, names):
    """(n, 2) keyframe points placed by hand, rows of NaN where the layout computes them; None if none is."""
    items = _listed_items(obj)
    given = [name in items and items[name].override for name in names]
    if not any(given):
        return None
    return np.array([tuple(items[name].point) if placed else (np.nan, np.nan) for name, placed in zip(names, given)])


def _construct(sm, topology, keyframes, options, points, names):
    try:
        return sm.ShapeManifold(topology, keyframes, options, points)
    except (ValueError, RuntimeError) as error:
        raise UserError(f"Could not build the shape manifold: {sm.named_keyframes(str(error), names)}") from None


def validate(obj):
    """Every check of build() that needs no solving (raises UserError; changes nothing)."""
    check_object(obj)
    read_keyframes(obj, chosen_keyframes(obj))


def build(obj, force=False):
    """The object's manifold, built now if there is no current one. Stores the keyframes' domain points
    in the settings. Raises UserError (and then changes nothing)."""
    check_object(obj)
    sm = _native()
    names = chosen_keyframes(obj)
    keyframes = read_keyframes(obj, names)
    settings_key = _settings_key(obj, names)
    entry = session.entries.get(obj.name)
    settings = settings_of(obj)
    if not force and entry is not None and entry.settings_key == settings_key and entry.data_key == keyframes.digest:
        if entry.reconstruction == settings.reconstruction:
            return entry
        if not _being_baked(entry):   # Quality: the same manifold, another solver
            session.wait_for_previews()   # no preview may solve on the manifold while its solver changes
            entry.manifold.set_reconstruction_options(_reconstruction_options(sm, settings))
            entry.reconstruction = settings.reconstruction
            return entry
        # A background bake is solving on this manifold: a new one for the new Quality leaves it alone.
    distinct = list(keyframes.names)
    options = _options(sm, obj, distinct, keyframes.twins)
    manifold = _construct(sm, keyframes.topology, keyframes.positions, options, _given_points(obj, distinct),
                          distinct)
    # Only now, with everything checked, change the settings.
    sync_keyframes(obj)
    entry = Entry(manifold, keyframes, _settings_key(obj, names), settings.reconstruction)
    items = {item.name: item for item in settings.keyframes}
    for name in names:
        if name in entry.twins and items[name].override:
            continue   # a copy placed by hand when it was a shape of its own keeps that place for when it is again
        point = entry.keyframe_points[distinct.index(entry.keyframe_of(name))]
        items[name].point = (float(point[0]), float(point[1]))
        items[name].has_point = True
    session.entries[obj.name] = entry
    update_picture(obj)
    return entry


def built_summary(entry):
    """What was built, for the status bar: the keyframes and which chosen keys are copies of them."""
    copies = keyframe_input.twins_note(entry.twins)
    return (f"Shape manifold of {len(entry.names)} keyframes: {', '.join(entry.names)}"
            f"{f' ({copies})' if copies else ''}")


def _being_baked(entry):
    """Whether a background bake's thread is solving on the entry's manifold now."""
    return any(job.plan.entry is entry for job in bake_job.running_jobs())


def outside_warning(entry):
    """A sentence for the artist when the free path leaves the domain (frames there show its outline), else None."""
    if not entry.path_outside:
        return None
    return ("Part of the path lies outside the domain: frames there show the shape at its edge. Keep the path "
            "inside, or use Through Keyframes.")


def topology_warnings(entry):
    """Sentences for the artist on what of the mesh the frames treat apart (fins, non-orientable seams,
    vertices on no face), which still bakes."""
    return [note[0].upper() + note[1:] for note in _native().mesh_files.topology_notes(entry.manifold.topology.report)]


def fold_warning(entry):
    """A sentence for the artist when the entry's domain folds over itself (where weights can jump), else None."""
    folded = entry.manifold.domain.folded_triangle_count
    if folded == 0:
        return None
    total = len(entry.tessellation_triangles)
    return (f"The domain folds over itself ({folded} of {total} drawn triangles): the shape can jump where the "
            "path crosses a fold. Spread the keyframe points apart, or turn on Relax Layout and Reset Layout.")


def current_entry(obj):
    """The cached manifold if it matches the current settings (cheap check, for drawing), else None."""
    entry = session.entries.get(obj.name) if obj is not None else None
    if entry is None or obj.type != 'MESH' or obj.data.shape_keys is None:
        return None
    return entry if entry.settings_key == _settings_key(obj, chosen_keyframes(obj)) else None


def forget(obj):
    session.entries.pop(obj.name, None)


def _native():
    try:
        return native.module()
    except native.NativeModuleError as error:
        raise UserError(f"The shape_manifold module is not available: {error}") from None


def move_keyframe_point(obj, name, point):
    """Places keyframe `name` at a domain point by hand and rebuilds; on failure restores the setting."""
    settings = settings_of(obj)
    item = settings.keyframes.get(name)
    if item is None:
        raise UserError(f"'{name}' is not in the keyframe list")
    twins = read_keyframes(obj, chosen_keyframes(obj)).twins
    if name in twins:
        raise UserError(f"'{name}' copies '{twins[name]}' and sits at its point: place '{twins[name]}'")
    before = (tuple(item.point), item.override)
    item.point, item.override = (float(point[0]), float(point[1])), True
    try:
        return build(obj)
    except UserError:
        item.point, item.override = before
        raise


def reset_layout(obj):
    for item in settings_of(obj).keyframes:
        item.override = False
    return build(obj)


# -- the path ---------------------------------------------------------------------------------------

def path_array(obj):
    settings = settings_of(obj)
    points = np.empty(2 * len(settings.path_points), dtype=np.float64)
    settings.path_points.foreach_get("co", points)
    return points.reshape(-1, 2)


def set_path(obj, points, closed=None):
    """Sets a free path through (p, 2) domain points; a path through keyframes stays one while its points
    and closing are unchanged (the path editor confirming it as it was)."""
    settings = settings_of(obj)
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if not np.all(np.isfinite(points)):
        raise UserError("A path point is NaN or infinite")
    unchanged = np.array_equal(points, path_array(obj)) and (closed is None or bool(closed) == settings.path_closed)
    if not unchanged:
        settings.path_keys.clear()
    _store_path(settings, points, closed)
    update_picture(obj)


def _store_path(settings, points, closed):
    settings.path_points.clear()
    for point in points:
        settings.path_points.add().co = (float(point[0]), float(point[1]))
    if closed is not None:
        settings.path_closed = bool(closed)


def _why_not_a_keyframe(obj, name):
    """A shape key name the path cannot visit, with what the artist can do about it."""
    if name in obj.data.shape_keys.key_blocks:
        return f"{name!r} (tick it in the keyframe list to go through it)"
    return f"{name!r} (no shape key of {obj.name!r} has this name)"


def path_through_keyframes(obj, names=None, closed=False):
    """Sets the path through the named keyframes in order (default: all, in key order): its frames blend
    only consecutive keys and their neighbours in that order. A Keyframe Order layout follows the path."""
    entry = build(obj)
    names = list(entry.chosen if names is None else names)
    unknown = [name for name in names if name not in entry.chosen]
    if unknown:
        raise UserError(f"Not keyframes: {', '.join(_why_not_a_keyframe(obj, name) for name in unknown)}")
    _sequence_of(entry, names, closed)   # refuses an order no sequence can take, before anything changes
    settings = settings_of(obj)
    before = ([(item.name, item.fingerprint, item.frame) for item in settings.path_keys], settings.path_closed,
              settings.return_frame)
    # The keys' frames start evenly spaced, as a bake Per Segment would place them.
    frames = [settings.start_frame + i * settings.frames_per_segment for i in range(len(names) + 1)]
    _store_visits(settings, [(name, _fingerprint(obj, name), frame) for name, frame in zip(names, frames)], closed,
                  frames[-1])
    try:
        entry = build(obj)   # a Keyframe Order layout is drawn anew for this order
    except UserError:
        _store_visits(settings, *before)
        raise
    _store_path(settings, entry.keyframe_points[[entry.names.index(entry.keyframe_of(name)) for name in names]], closed)
    update_picture(obj)


def _store_visits(settings, visits, closed, return_frame):
    """Stores a path's visits, (name, _fingerprint(), frame) each, in order, and the frame a closed one is back
    at its first key."""
    settings.path_keys.clear()
    for name, fingerprint, frame in visits:
        item = settings.path_keys.add()
        item.name, item.fingerprint, item.frame = name, fingerprint, frame
    settings.path_closed = bool(closed)
    settings.return_frame = return_frame


def set_key_frames(obj, frames):
    """Sets the frame of each key of the path through keyframes (a closed path's list one longer: the frame
    it is back at its first key), for a bake At Key Frames. UserError without such a path, for another
    number of frames, frames that are not whole, outside a frame's range or that do not increase; nothing
    changes then."""
    settings = settings_of(obj)
    visits = len(settings.path_keys)
    if not visits:
        raise UserError("Key frames time a path through keyframes: use Through Keyframes first")
    lowest, highest = type(settings.path_keys[0]).bl_rna.properties["frame"].hard_min, \
        type(settings.path_keys[0]).bl_rna.properties["frame"].hard_max
    wrong = [frame for frame in frames if not (isinstance(frame, (int, float, np.integer, np.floating))
                                                and float(frame).is_integer() and lowest <= frame <= highest)]
    if wrong:
        raise UserError(f"Key frames must be whole frames from {lowest} to {highest}, got {', '.join(map(str, wrong))}")
    frames = [int(frame) for frame in frames]
    wanted = visits + (1 if settings.path_closed else 0)
    if len(frames) != wanted:
        raise UserError(f"The path visits {visits} keys{', and returns to its first' if settings.path_closed else ''}: "
                        f"give {wanted} frames, got {len(frames)}")
    if any(later <= earlier for earlier, later in zip(frames, frames[1:])):
        raise UserError(f"Key frames must increase along the path, got {', '.join(map(str, frames))}")
    for item, frame in zip(settings.path_keys, frames):
        item.frame = frame
    if settings.path_closed:
        settings.return_frame = frames[-1]


def timed_by_keys(settings):
    """Whether a bake places each key of the path at its own frame (At Key Frames, with a range of its own)."""
    return settings.frame_mode == 'KEY_FRAMES' and settings.frame_range == 'CUSTOM'


def key_times(settings):
    """The frames of the path's keys (a closed path's with the frame it is back at its first) for a bake At
    Key Frames, else None (the keys evenly apart)."""
    if not timed_by_keys(settings) or not len(settings.path_keys):
        return None
    frames = [item.frame for item in settings.path_keys]
    if settings.path_closed and settings.return_frame <= frames[-1]:
        raise UserError(f"Back at First Key (frame {settings.return_frame}) must come after the last key's frame "
                        f"({frames[-1]}): a closed path returns to its first key after its last")
    return frames + ([settings.return_frame] if settings.path_closed else [])


def spline(obj):
    sm = _native()
    return sm.InterpolatingSpline(path_array(obj), closed=settings_of(obj).path_closed)


def keyframe_sequence(obj, entry):
    """The KeyframeSequence of a path through keyframes, or None for a free path."""
    settings = settings_of(obj)
    names = path_visits(obj)
    if not names:
        return None
    gone = [name for name in names if name not in entry.chosen]
    if gone:
        raise UserError(f"The path visits keys that are no longer keyframes: "
                        f"{', '.join(_why_not_a_keyframe(obj, name) for name in gone)}; or use Through Keyframes "
                        "again, or Edit Path")
    return _native().sampling.played_sequence(entry.manifold, _sequence_of(entry, names, settings.path_closed,
                                                                           key_times(settings)),
                                              {'AUTO': None, 'EVEN': True, 'SLOW': False}[settings.key_speed])


def _sequence_of(entry, names, closed, times=None):
    """The KeyframeSequence visiting the entry's keyframes `names` in order (at frames `times`, or evenly);
    UserError if it cannot."""
    sm = _native()
    if closed and len(names) > 1 and names[-1] in entry.twins and entry.keyframe_of(names[-1]) == entry.keyframe_of(names[0]):
        raise UserError(f"Cannot go through {', '.join(repr(n) for n in names)} and back: '{names[-1]}' copies "
                        f"'{entry.twins[names[-1]]}', the first key, to which a closed path returns by itself: untick "
                        f"'{names[-1]}', or untick Closed Path")
    try:
        return sm.KeyframeSequence(len(entry.names), [entry.names.index(entry.keyframe_of(name)) for name in names],
                                   closed, times)
    except ValueError as error:
        message = sm.named_keyframes(str(error), entry.names).replace("key_times", "the keys' frames")
        copies = keyframe_input.twins_note({name: entry.twins[name] for name in names if name in entry.twins})
        raise UserError(f"Cannot go through {', '.join(repr(n) for n in names)}: {message}"
                        f"{f' ({copies})' if copies else ''}") from None


def _clamped_position(obj, position):
    """A path position in [0, 1] (default: the setting); UserError if it is not a number."""
    position = settings_of(obj).path_position if position is None else position
    if not np.isfinite(position):
        raise UserError(f"The path position must be a number in [0, 1], got {position}")
    return float(np.clip(position, 0.0, 1.0))


def position_weights(obj, entry, position=None):
    """(n,) weights at a path position in [0, 1] (default: the setting) and its domain point; None without a path."""
    position = _clamped_position(obj, position)
    sequence = keyframe_sequence(obj, entry)
    if sequence is not None:
        weights = sequence.weights_at(position * sequence.segment_count)
        return weights, weights @ entry.keyframe_points
    curve = spline(obj)
    if curve.point_count == 0:
        return None
    point = np.asarray(curve.evaluate(position * curve.segment_count))
    return entry.manifold.weights_at(point), point


def _spacing(sm, settings):
    return {'PARAMETER': sm.PathSpacing.Parameter, 'ARC_LENGTH': sm.PathSpacing.ArcLength,
            'SHAPE_CHANGE': sm.PathSpacing.ShapeChange}[settings.spacing]


def frames_to_bake(obj, entry):
    """(sampling.PathFrames of the frames to bake, start frame)."""
    settings = settings_of(obj)
    sm = _native()
    start, count = frame_range(obj)
    timed = timed_by_keys(settings)
    if timed and not len(settings.path_keys):
        raise UserError("At Key Frames times a path through keyframes, and this path is a free one: use Through "
                        "Keyframes, or another frame mode")
    if timed:
        start = settings.path_keys[0].frame
    per_segment = settings.frames_per_segment if settings.frame_mode == 'PER_SEGMENT' and settings.frame_range == 'CUSTOM' else None
    frames = sm.sampling.frames_of(entry.manifold, current_path(obj, entry), count, per_segment, _spacing(sm, settings),
                                   settings.ease_ends, every_frame=timed)
    entry.samples_outside = frames.outside
    return frames, start


def current_path(obj, entry):
    """The object's path: its KeyframeSequence when it goes through keyframes, else its InterpolatingSpline."""
    sequence = keyframe_sequence(obj, entry)
    return sequence if sequence is not None else spline(obj)


def frame_range(obj, scene=None):
    """(start frame, frame count) the bake will use (count for the COUNT mode)."""
    settings = settings_of(obj)
    if settings.frame_range == 'SCENE':
        scene = scene or bpy.context.scene
        return scene.frame_start, scene.frame_end - scene.frame_start + 1
    return settings.start_frame, settings.frame_count


def fit_scene_range(scene, start, count):
    """Sets the scene's frame range to frames start .. start + count - 1 and says what it got, a phrase
    starting with a capital: Blender keeps a scene's range at frame 0 or later, so frames of a bake before 0
    lie outside it, and a bake wholly before frame 0 leaves the range as it is."""
    end = start + count - 1
    if end < 0:
        return (f"Scene range left at {scene.frame_start} .. {scene.frame_end}: the bake's frames {start} .. {end} "
                "lie before frame 0, where a scene's range cannot start; start the bake at 0 or later to fit it")
    scene.frame_start, scene.frame_end = max(start, 0), end
    said = f"Scene range {scene.frame_start} .. {scene.frame_end}"
    if start < 0:
        said += (f" (a scene's range starts at frame 0 at the earliest: frames {start} .. -1 of the bake lie "
                 "before it; start the bake at 0 or later to fit it)")
    return said


def planned_range(obj, scene=None):
    """(start frame, number of frames) the next bake will write."""
    settings = settings_of(obj)
    start, count = frame_range(obj, scene)
    try:
        times = key_times(settings)
    except UserError:   # the bake says what is wrong; the panel shows the range as it stands
        times = None
    if times is not None:
        return times[0], max(_native().sampling.whole_frame_count(times, settings.path_closed), 1)
    if settings.frame_mode == 'PER_SEGMENT' and settings.frame_range == 'CUSTOM':
        points = len(settings.path_points)
        segments = points if settings.path_closed else max(points - 1, 0)
        count = max(segments * settings.frames_per_segment + (0 if settings.path_closed else 1), 1)
    return start, count


# -- preview ----------------------------------------------------------------------------------------

def write_preview(obj, positions):
    """Shows (#V, 3) positions through the preview shape key, alone (baking.pin_preview) until the timeline
    moves; its value stays 0, so that it adds to nothing when it is not shown alone."""
    from . import baking
    with session.own_writes(obj):
        active = obj.active_shape_key_index
        block = baking.ensure_preview_block(obj)
        obj.active_shape_key_index = active
        blender_mesh.set_key_positions(block, positions)
        block.value = 0.0
        baking.pin_preview(obj)
        obj.data.update()


def solve_preview(entry, point):
    """(positions (#V, 3), report) of the fast shape at a domain point of an entry's manifold; touches no
    Blender data (any thread: the path editor solves its previews on preview_job's thread)."""
    return entry.manifold.preview(np.asarray(point, dtype=np.float64))


def preview_at(obj, point, entry=None):
    """The fast shape at a domain point written to the preview key; returns the report."""
    check_writable(obj, "a preview")
    positions, report = solve_preview(entry or build(obj), point)
    write_preview(obj, positions)
    return report


def position_target(obj, entry, position=None):
    """What the shape at a path position (default: the setting) is solved from: (KeyframeSequence, s)
    through keyframes, else (None, (n,) weights); None without a path."""
    sequence = keyframe_sequence(obj, entry)
    if sequence is None:
        at = position_weights(obj, entry, position)
        return None if at is None else (None, at[0])
    return sequence, _clamped_position(obj, position) * sequence.segment_count


def solve_position_preview(entry, target):
    """(positions (#V, 3), report) of the fast shape at a position_target() of an entry's manifold; touches
    no Blender data (any thread)."""
    sequence, at = target
    if sequence is not None:
        return entry.manifold.preview_sequence(sequence, at)
    return entry.manifold.preview_weights(at)


def _position_preview_input(obj, position):
    """(entry, position_target()) of the shape at a path position (default: the setting); builds the manifold."""
    if current_entry(obj) is None:
        validate(obj)
    check_writable(obj, "a preview")
    if len(settings_of(obj).path_points) == 0:
        raise UserError("There is no path yet: use Edit Path, or Path Through Keyframes")
    entry = build(obj)
    return entry, position_target(obj, entry, position)


def preview_position(obj, position=None):
    """The fast shape at a path position written to the preview key before returning; returns the report."""
    session.drop_position_previews()   # a slider preview still solving must not overwrite this one
    positions, report = solve_position_preview(*_position_preview_input(obj, position))
    write_preview(obj, positions)
    return report


def request_position_preview(obj):
    """preview_position() at the slider's setting with the solve on a thread (session.position_previews):
    _write_position_preview writes the newest solved shape from a timer, so dragging the slider over a
    large mesh keeps Blender responsive."""
    from . import preview_job
    entry, at = _position_preview_input(obj, None)
    if session.position_previews is None:
        session.position_previews = preview_job.PreviewJob()
        session.preview_jobs.add(session.position_previews)
    target = (obj.name, obj.as_pointer(), entry)   # written only to this object while this entry is its own
    session.position_previews.request(lambda: solve_position_preview(entry, at)[0], tag=target)
    if not bpy.app.timers.is_registered(_write_position_preview):
        bpy.app.timers.register(_write_position_preview, first_interval=POSITION_PREVIEW_POLL_SECONDS)


def _write_position_preview():
    """Timer of request_position_preview: writes a solved shape; polls again while one is being solved."""
    job = session.position_previews
    if job is None:
        return None
    busy = job.busy   # read before take(): a solve that ends in between is taken on the next call
    result = job.take()
    if result is not None:
        name, pointer, entry = result.tag
        obj = bpy.data.objects.get(name)
        current = (obj is not None and obj.as_pointer() == pointer and session.entries.get(name) is entry
                   and obj.data is not None and obj.data.shape_keys is not None
                   and len(obj.data.vertices) == entry.vertex_count)
        if current and result.error is not None:
            entry.message = f"Preview failed: {result.error}"
            print(f"Shape Manifold: preview failed: {result.error}")
        elif current:
            write_preview(obj, result.value)
    return POSITION_PREVIEW_POLL_SECONDS if busy else None


def set_path_position_quietly(obj, position):
    """Sets the slider without its update (the caller has just previewed there)."""
    session.quiet = True
    try:
        settings_of(obj).path_position = position
    finally:
        session.quiet = False
    update_picture(obj)


def path_position_changed(obj):
    """Update of the path position slider: preview there (errors go to the panel's message line). With a
    window the shape is solved on a thread and written when done; headless (scripts), before returning."""
    if session.quiet:
        return
    try:
        check_object(obj)
        if bpy.app.background:
            preview_position(obj)
        else:
            request_position_preview(obj)
        entry = session.entries.get(obj.name)
        if entry is not None:
            entry.message = ""
        update_picture(obj)
    except UserError as error:
        entry = session.entries.get(obj.name)
        if entry is not None:
            entry.message = str(error)
        print(f"Shape Manifold: {error}")


# -- bake -------------------------------------------------------------------------------------------

def sample_frames(entry, path_frames, progress=None, chunk=None):
    """(m, #V, 3) frames of a sampling.PathFrames of an entry's manifold with the bake's solver, in chunks
    for progress."""
    count = len(path_frames)
    chunk = chunk or max(8, (count + 9) // 10)
    frames = []
    for begin in range(0, count, chunk):
        frames.append(_solved(entry, path_frames, begin, begin + chunk))
        if progress is not None:
            progress(min(begin + chunk, count))
    return np.concatenate(frames) if frames else np.zeros((0, entry.vertex_count, 3))


def check_local(obj, what):
    """Raises UserError if obj or its mesh is linked from a library: `what` (a bake, Clear Bake) changes
    shape keys, which a linked mesh does not keep (the change is not saved)."""
    linked = (f"'{obj.name}' is linked from the library '{obj.library.filepath}'" if obj.library is not None else
              f"The mesh '{obj.data.name}' of '{obj.name}' is linked from the library '{obj.data.library.filepath}'"
              if obj.data.library is not None else None)
    if linked:
        raise UserError(f"{linked}, which keeps no shape keys changed here, so {what} would be lost. Make it local "
                        "first (Object > Relations > Make Local > Selected Objects and Data)")


def check_writable(obj, what):
    """Raises UserError unless obj's shape keys are this file's to write: `what` (a bake, a preview) writes
    shape keys, which belong to the mesh, so a linked mesh would not keep them (check_local) and a mesh
    shared by other objects would change them all."""
    check_local(obj, what)
    sharing = [other.name for other in bpy.data.objects if other.data == obj.data and other != obj]
    if sharing:
        raise UserError(f"'{obj.name}' shares its mesh '{obj.data.name}' with {', '.join(repr(n) for n in sharing)}: "
                        f"shape keys belong to the mesh, so {what} would change them all. Make it single-user first "
                        "(Object > Relations > Make Single User > Object & Data)")


def check_bake(obj):
    """Every check of a bake that needs no solving (raises UserError)."""
    check_object(obj)
    settings = settings_of(obj)
    if settings.frame_range == 'SCENE' and frame_range(obj)[1] < 2:
        scene = bpy.context.scene
        raise UserError(f"The scene's frame range {scene.frame_start} .. {scene.frame_end} holds fewer than the 2 "
                        "frames a bake needs: widen it, or give the bake its own range (Custom)")
    check_writable(obj, "a bake")
    if settings.output == 'SHAPE_KEYS' and not obj.data.shape_keys.use_relative:
        raise UserError("The shape keys are absolute (Relative is off): bake to PC2, or turn Relative on")
    if settings.output == 'PC2':
        from . import baking
        try:
            baking.resolve_cache_path(settings.cache_filepath)
        except ValueError as error:
            raise UserError(str(error)) from None


class BakePlan:
    """What a bake will solve, checked: the object's name and vertex count, the manifold, the frames
    (sampling.PathFrames: their weights (m, n) and domain points (m, 2)) and the start frame. Holds no
    Blender data, so that the frames can be solved away from Blender's thread."""

    def __init__(self, obj, entry, frames, start):
        self.object_name = obj.name
        self.vertex_count = len(obj.data.vertices)
        self.entry, self.frames, self.start = entry, frames, start
        self.missed_keys = None   # missed_keys_warning() of the frames


def plan_bake(obj):
    """Every check of a bake and its frames' weights, before anything is solved or written (raises UserError)."""
    check_bake(obj)
    if current_entry(obj) is None:   # the keyframes' faults come before the path's
        validate(obj)
    if len(settings_of(obj).path_points) < 2:
        raise UserError("The path needs at least 2 points: use Edit Path, or Path Through Keyframes")
    entry = build(obj)
    frames, start = frames_to_bake(obj, entry)
    plan = BakePlan(obj, entry, frames, start)
    plan.missed_keys = missed_keys_warning(keyframe_sequence(obj, entry), frames.weights, settings_of(obj).spacing,
                                           entry.names)
    return plan


def missed_keys_warning(sequence, weights, spacing, names):
    """A sentence for the artist, naming the keys, when frames (weights (m, n) over the keyframes `names`)
    through keyframes in order show some of the path's keys on no frame, else None (and None for a free
    path)."""
    if sequence is None:
        return None
    visits = sequence.segment_count + (0 if sequence.closed else 1)
    missed = [names[key] for key in _native().sampling.keys_between_frames(sequence, weights)]
    if not missed:
        return None
    remedy = (f"bake at least {visits} frames" if spacing == 'PARAMETER' and len(weights) < visits
              else "use Uniform spacing")
    return (f"{', '.join(repr(name) for name in missed)} fall{'s' if len(missed) == 1 else ''} between frames "
            f"(the path visits {visits} keys): {remedy} to show every key")


def solve_bake(plan, first, last, cancellation=None):
    """(last - first, #V, 3) frames first .. last - 1 of a plan; touches no Blender data (any thread). A
    Cancellation requested meanwhile stops it, raising Cancelled."""
    return _solved(plan.entry, plan.frames, first, last, cancellation)


def _solved(entry, path_frames, begin, end, cancellation=None):
    """(end - begin, #V, 3) frames begin .. end - 1 of a sampling.PathFrames on the entry's manifold; a
    reconstruction that fails is a UserError."""
    try:
        frames, _ = path_frames.solve(entry.manifold, begin, end, cancellation=cancellation)
    except (ValueError, RuntimeError) as error:
        raise UserError(f"Reconstruction failed: {error}") from None
    return np.asarray(frames)


def _plan_holds(obj, plan):
    """Whether the object's keyframes, path and frame settings still give the plan's frames: what an undo
    or an edit while a background bake solves may have changed."""
    names = chosen_keyframes(obj)
    try:
        keyframes = read_keyframes(obj, names)
    except UserError:
        return False
    entry = plan.entry
    if entry.data_key != keyframes.digest or entry.settings_key != _settings_key(obj, names):
        return False
    try:
        frames, start = frames_to_bake(obj, entry)
    except (UserError, ValueError, RuntimeError):
        return False
    return start == plan.start and np.array_equal(frames.weights, plan.frames.weights)


def write_bake(obj, plan, frames, progress=None, scene=None):
    """Writes a plan's solved frames (shape keys or PC2), replacing the previous bake only. Returns
    (frame count, start frame, what was written). Raises UserError, changing nothing, if the write fails
    or the mesh changed since the plan."""
    from . import baking
    if obj.mode == 'EDIT' or obj.data.is_editmode:   # shape keys written now would be lost on leaving it
        raise UserError(f"'{plan.object_name}' is in Edit Mode: nothing was written; switch to Object Mode and "
                        "bake again")
    if obj.name != plan.object_name or len(obj.data.vertices) != plan.vertex_count or not _plan_holds(obj, plan):
        raise UserError(f"'{plan.object_name}' changed while the bake was solving (its keyframes, path or frame "
                        "settings; an undo, an edit): nothing was written; bake again")
    settings = settings_of(obj)
    count, start = len(frames), plan.start
    if settings.output == 'PC2':
        try:   # before anything is removed: a failed write leaves the earlier bake in place
            written = baking.write_cache_file(frames, settings.cache_filepath)
        except (OSError, ValueError) as error:
            raise UserError(f"Could not write the PC2 file: {error}") from None
    with session.own_writes(obj):
        baking.remove_bake(obj)
        baking.remove_preview_key(obj)
        if settings.output == 'PC2':
            baking.add_cache_modifier(obj, start, settings.cache_filepath)
        else:
            names = baking.write_keys(obj, frames, start, progress)
            written = f"{len(names)} shape keys {names[0]} .. {names[-1]}"
    if plan.entry.samples_outside:
        written += (f"; {plan.entry.samples_outside} frame(s) lie outside the domain and show the shape at its "
                    "nearest outline point: keep the path inside, or use Through Keyframes")
    adding = baking.keys_adding_to_bake(obj, range(start, start + count)) if settings.output == 'SHAPE_KEYS' else None
    for warning in (plan.missed_keys, adding):
        if warning:
            written += f"; {warning}"
    settings.baked_start, settings.baked_count = start, count
    if settings.set_scene_range:
        said = fit_scene_range(scene or bpy.context.scene, start, count)
        written += f"; {said[0].lower()}{said[1:]}"
    plan.entry.frame_points = plan.frames.points
    update_picture(obj)
    return count, start, written


def bake(obj, progress=None, scene=None):
    """Plans, solves and writes a bake in one call (scripts; the panel's Bake runs the solving in the
    background, bake_job.py). progress(done, total) follows both halves. Returns write_bake()'s result.
    UserError while the panel bakes the same object: the two would write over each other."""
    if obj.name in session.bakes_in_progress:
        raise UserError(f"A bake of '{obj.name}' is running in the panel: wait for it, or press Esc to cancel it")
    plan = plan_bake(obj)
    total = 2 * len(plan.frames)
    frames = sample_frames(plan.entry, plan.frames, None if progress is None else lambda done: progress(done, total))
    return write_bake(obj, plan, frames, None if progress is None else
                      lambda done: progress(len(frames) + done, total), scene)


def clear_bake(obj):
    from . import baking
    check_object(obj)
    check_local(obj, "Clear Bake")
    with session.own_writes(obj):
        removed = baking.remove_bake(obj)
        baking.remove_preview_key(obj)
    settings = settings_of(obj)
    settings.baked_count = 0
    entry = session.entries.get(obj.name)
    if entry is not None:
        entry.frame_points = None
        update_picture(obj)
    return removed


# -- the picture ------------------------------------------------------------------------------------

def render_picture(obj, size=PICTURE_SIZE, entry=None):
    """(size, size, 4) RGBA of the domain with the path, or None without a built manifold."""
    entry = entry or session.entries.get(obj.name)
    if entry is None:
        return None
    settings = settings_of(obj)
    path = path_array(obj)
    curve = marker = None
    entry.path_outside = False
    if len(path) > 0:
        try:
            curve = path_drawing(obj, entry)
            marker = position_weights(obj, entry)[1]
            if len(settings.path_keys) == 0:
                entry.path_outside = _native().sampling.samples_outside(entry.manifold, curve) > 0
        except Exception:  # a picture must never fail an operator
            curve = marker = None
    items = {item.name: item for item in settings.keyframes}
    placed = [bool(items[name].override) if name in items else False for name in entry.names]
    scene = _native().domain_scene
    layers = scene.domain_layers(entry.outline, entry.keyframe_points, entry.labels(), entry.control_triangles,
                                 placed=placed, curve=curve, closed=settings.path_closed, path_points=path,
                                 frame_points=entry.frame_points if settings.baked_count else None,  # none once undone
                                 marker=marker)
    rgba, _ = picture.draw_domain(size, size, layers, scene.BACKGROUND)
    return rgba


def path_drawing(obj, entry):
    """(k, 2) drawing of the path in the domain: a sequence's curve sum_j c_j p_j, or the spline."""
    return _native().sampling.drawing(entry.manifold, current_path(obj, entry))


def update_picture(obj, size=None):
    """Redraws the panel's picture of the object's domain (if it has a built manifold), `size` pixels
    square (default: the size it has)."""
    entry = session.entries.get(obj.name)
    previews = session.previews
    if entry is None or previews is None:
        return
    entry.picture_size = size or entry.picture_size
    rgba = render_picture(obj, entry.picture_size, entry)
    session.picture_generation += 1
    name = f"{obj.name}:{session.picture_generation}"
    old = [key for key in previews.keys() if key.rsplit(":", 1)[0] == obj.name]
    preview = previews.new(name)
    preview.image_size = (entry.picture_size, entry.picture_size)
    preview.image_pixels_float.foreach_set(rgba.ravel())
    entry.picture_icon = preview.icon_id    # 0 in background mode (no icons without a window)
    entry.picture_name = name
    for key in old:
        del previews[key]
    for window in getattr(bpy.context.window_manager, "windows", []):
        for area in window.screen.areas:
            if area.type == 'VIEW_3D':
                area.tag_redraw()


def fit_picture(obj, pixels):
    """Asks for the panel picture to be redrawn at `pixels` (its size on screen) when it is drawn at
    another size: from a timer, since a panel's draw may not change data."""
    entry = session.entries.get(obj.name)
    pixels = int(min(max(pixels, PICTURE_MIN_SIZE), PICTURE_MAX_SIZE))
    if entry is None or abs(pixels - entry.picture_size) < PICTURE_SIZE_STEP or entry.picture_resizing:
        return
    entry.picture_resizing = True

    def redraw(name=obj.name):
        entry.picture_resizing = False
        target = bpy.data.objects.get(name)
        if target is not None:
            update_picture(target, pixels)
    bpy.app.timers.register(redraw, first_interval=0.05)


def save_picture(obj, filepath, size=512):
    """Writes the domain picture (with the path) to a PNG; builds the manifold if needed."""
    entry = build(obj)
    rgba = render_picture(obj, size, entry)
    image = bpy.data.images.new("Shape Manifold Domain (temporary)", size, size, alpha=True)
    try:
        image.pixels.foreach_set(rgba.ravel())
        image.filepath_raw = filepath
        image.file_format = 'PNG'
        image.save()
    finally:
        bpy.data.images.remove(image)
    return filepath

"""Settings stored on the object (Object.shape_manifold), so that they are saved in the .blend and
undone with it: the keyframe choice and layout overrides, the manifold options, the path and the bake
settings. Nothing here imports numpy or the native module."""

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty,
                       IntProperty, PointerProperty, StringProperty)

LAYOUT_METHODS = (
    ('LLE', "LLE", "Locally linear embedding (the paper's choice)"),
    ('ISOMAP', "Isomap", "Geodesic distances in the neighbour graph, then classical MDS"),
    ('LTSA', "LTSA", "Local tangent space alignment"),
    ('SEQUENCE', "Keyframe Order", "The keyframes round a circle (Closed Path) or along an arc, in the order of "
     "the path through them (else of the list): a path through keyframes runs along the domain's rim"),
)
INTERPOLATION_MODES = (
    ('EXACT', "Exact", "The domain passes exactly through every keyframe"),
    ('PROGRESSIVE', "Progressive", "The paper's progressive interpolation (smoother, keyframes nearly reproduced)"),
)
RECONSTRUCTION_MODES = (
    ('AUTO', "Automatic", "The recommended solver for animation: fast, at every size"),
    ('ACCURATE', "Accurate", "Refine every frame on the shell energy: edge lengths a little closer to the blend's, "
     "but patches can snap between frames, and seconds to minutes a frame on large meshes (for stills)"),
    ('FAST', "Fast", "The live preview's solver: quick, and its motion is even"),
)
FRAME_MODES = (
    ('COUNT', "Frame Count", "A number of frames along the whole path"),
    ('PER_SEGMENT', "Per Segment", "A number of frames between consecutive path points"),
    ('KEY_FRAMES', "At Key Frames", "Each key of a path through keyframes at its own frame: a frame at every frame "
     "between, the motion timed by them (keys at uneven frames move evenly)"),
)
SPACINGS = (
    ('PARAMETER', "Uniform", "Equal steps of the curve parameter: every segment gets the same number of frames "
     "(through keyframes, each key on the frame nearest its share where the frames do not divide evenly)"),
    ('ARC_LENGTH', "Arc Length", "Equal steps of length along the path: constant speed through the domain"),
    ('SHAPE_CHANGE', "Shape Change", "Equal steps of shape change, the whole mesh's turns and moves included: keyframe gaps of equal size give even motion"),
)
KEY_SPEEDS = (
    ('AUTO', "Automatic", "Even on a closed path, as a cycle keeps moving through its keys; on an open one the "
     "motion slows where it turns at a key, easing through distinct poses"),
    ('EVEN', "Even", "Where the motion turns at a key, its speed there is raised towards that of the motion "
     "around it (at most twice)"),
    ('SLOW', "Slow at Turns", "Slows where the motion turns at a key, as the keys in order blend by themselves"),
)
OUTPUTS = (
    ('SHAPE_KEYS', "Shape Keys", "One shape key per frame, keyed to show at its frame"),
    ('PC2', "PC2 Cache", "A PC2 point cache played by a Mesh Cache modifier (for long sequences)"),
)


def _get_path_position(settings):
    return settings.get("path_position", 0.0)


def _set_path_position(settings, value):
    # A setter rather than an update function: Blender tags the object's geometry after an update
    # function, which would make the add-on read the keyframes again (session.py) after every move.
    settings["path_position"] = min(max(float(value), 0.0), 1.0)
    # Importing here keeps numpy and the native module out of registration.
    from . import core
    core.path_position_changed(settings.id_data)


class ShapeManifoldKeyframe(bpy.types.PropertyGroup):
    """One shape key of the mesh as a candidate keyframe (`name` is the shape key's name)."""

    use: BoolProperty(name="Keyframe", description="Use this shape key as a keyframe of the shape manifold",
                      default=True)
    point: FloatVectorProperty(name="Domain Point", description="Place of this keyframe in the 2D domain "
                               "(computed by Build, or set by dragging it in the path editor)",
                               size=2, default=(0.0, 0.0))
    has_point: BoolProperty(name="Has Point", description="The domain point has been computed or set",
                            default=False)
    override: BoolProperty(name="Placed by Hand", description="Keep this keyframe's domain point instead of "
                           "the computed layout", default=False)


class ShapeManifoldPathPoint(bpy.types.PropertyGroup):
    """A point of the path in the 2D domain."""

    co: FloatVectorProperty(name="Point", description="Position in the 2D domain", size=2, default=(0.0, 0.0))


class ShapeManifoldKeyName(bpy.types.PropertyGroup):
    """A shape key, by its `name`: a keyframe a path visits, or a key the add-on wrote."""

    fingerprint: StringProperty(name="Fingerprint", description="Digest of a visited key's stored coordinates "
                                "when the path was made: the path follows the key renamed only while it holds "
                                "them (empty: not recorded)", default="")
    frame: IntProperty(name="Frame", description="Frame of this key of the path in a bake At Key Frames",
                       default=1, min=-100000, max=1000000)


class ShapeManifoldSettings(bpy.types.PropertyGroup):
    """Everything the add-on keeps on an object."""

    keyframes: CollectionProperty(type=ShapeManifoldKeyframe, name="Keyframes",
                                  description="The mesh's shape keys and whether each is a keyframe")
    active_keyframe: IntProperty(name="Active Keyframe", description="Row of the keyframe list", default=0, min=0)

    layout_method: EnumProperty(name="Layout", description="How keyframes are placed in the 2D domain",
                                items=LAYOUT_METHODS, default='LLE')
    neighbours: IntProperty(name="Neighbours", description="Neighbours of each keyframe in the layout "
                            "(0: half the keyframes, the paper's choice)", default=0, min=0, max=64)
    relax_layout: BoolProperty(name="Relax Layout", description="Where the domain folds over itself, spread "
                               "the keyframes just enough that it does not (off: always the raw layout, as the "
                               "paper draws it, where weights can jump)", default=True)
    interpolation: EnumProperty(name="Interpolation", description="How the domain's surface passes through "
                                "the keyframes", items=INTERPOLATION_MODES, default='EXACT')
    progressive_steps: IntProperty(name="Steps", description="Steps of progressive interpolation "
                                   "(the paper uses 5)", default=5, min=0, max=100)
    domain_tessellation: IntProperty(name="Domain Detail", description="Tessellation of each control "
                                     "triangle, for locating points and drawing the domain",
                                     default=16, min=2, max=64)

    path_points: CollectionProperty(type=ShapeManifoldPathPoint, name="Path",
                                    description="The path through the domain (an interpolating spline)")
    path_keys: CollectionProperty(type=ShapeManifoldKeyName, name="Path Keyframes",
                                  description="The keyframes a Through Keyframes path visits, in order: its frames "
                                  "blend only the two keys around them and their neighbours in this order "
                                  "(empty: a free path through its points)")
    path_closed: BoolProperty(name="Closed Path", description="The path returns to its first point (cycles)",
                              default=False)
    return_frame: IntProperty(name="Back at First Key", description="Frame at which a closed path through "
                              "keyframes is back at its first key, in a bake At Key Frames", default=25,
                              min=-100000, max=1000000)
    path_position: FloatProperty(name="Path Position", description="Show the shape at this point along the "
                                 "path (0: first point, 1: last), without baking", default=0.0, min=0.0,
                                 max=1.0, subtype='FACTOR', get=_get_path_position,
                                 set=_set_path_position)

    frame_range: EnumProperty(name="Range", description="Which frames the bake fills",
                              items=(('CUSTOM', "Custom", "Start frame and frames set here"),
                                     ('SCENE', "Scene", "The scene's frame range")), default='CUSTOM')
    start_frame: IntProperty(name="Start Frame", description="Frame of the path's first point",
                             default=1, min=-100000, max=1000000)
    frame_mode: EnumProperty(name="Frames", description="How the number of frames is given", items=FRAME_MODES,
                             default='COUNT')
    frame_count: IntProperty(name="Frame Count", description="Frames along the whole path", default=48, min=2,
                             max=100000)
    frames_per_segment: IntProperty(name="Per Segment", description="Frames from one path point to the next",
                                    default=12, min=1, max=10000)
    spacing: EnumProperty(name="Spacing", description="Where frames fall along the path", items=SPACINGS,
                          default='PARAMETER')
    ease_ends: BoolProperty(name="Ease Ends", description="An open path starts from rest and comes to rest: its "
                            "first and last segments ease in and out, every key keeps its frame (off: it starts "
                            "and stops at full speed, as linear keys do; a closed path loops and has no ends)",
                            default=False)
    key_speed: EnumProperty(name="Speed", description="How a path through keyframes moves through its keys",
                            items=KEY_SPEEDS, default='AUTO')
    reconstruction: EnumProperty(name="Quality", description="Solver of the baked frames",
                                 items=RECONSTRUCTION_MODES, default='AUTO')
    output: EnumProperty(name="Output", description="What the bake writes", items=OUTPUTS, default='SHAPE_KEYS')
    cache_filepath: StringProperty(name="Cache File", description="PC2 file of the PC2 output "
                                   "(// is relative to the .blend)", default="//shape_manifold.pc2",
                                   subtype='FILE_PATH')
    set_scene_range: BoolProperty(name="Set Scene Range", description="After baking, set the scene's frame "
                                  "range to the baked frames", default=False)

    bake_keys: CollectionProperty(type=ShapeManifoldKeyName, name="Baked Keys",
                                  description="The shape keys the last bake wrote: the only keys a bake replaces "
                                  "or Clear Bake removes")
    preview_key: StringProperty(name="Preview Key", description="The shape key the add-on shows previews in "
                                "(empty: none)", default="")
    preview_pinned: BoolProperty(name="Preview Pinned", description="The add-on shows its preview key alone "
                                 "(Shape Key Lock on it) until the timeline moves, and gives back the lock and "
                                 "active key below then", default=False)
    pinned_over_lock: BoolProperty(name="Lock Before Preview", description="Shape Key Lock as it was before the "
                                   "preview was pinned", default=False)
    pinned_over_key: StringProperty(name="Active Key Before Preview", description="The active shape key before the "
                                    "preview was pinned (empty: none)", default="")
    bake_action: StringProperty(name="Bake Action", description="The action a bake created on shape keys that had "
                                "none, removed with the bake once it animates nothing else (empty: none)", default="")
    baked_start: IntProperty(name="Baked Start", description="First frame of the last bake", default=0)
    baked_count: IntProperty(name="Baked Frames", description="Frames written by the last bake (0: none)",
                             default=0, min=0)


classes = (
    ShapeManifoldKeyframe,
    ShapeManifoldPathPoint,
    ShapeManifoldKeyName,
    ShapeManifoldSettings,
)


def register_properties():
    bpy.types.Object.shape_manifold = PointerProperty(type=ShapeManifoldSettings, name="Shape Manifold",
                                                      description="Shape Manifold settings of this object")


def unregister_properties():
    del bpy.types.Object.shape_manifold

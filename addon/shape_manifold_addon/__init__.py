"""Shape Manifold: interpolate pose shape keys through a 2D domain of shapes, preview live, bake to keys.

Blend poses by their edge lengths and dihedral angles (Xu et al. 2021) instead of per vertex: limbs
turn instead of collapsing. Sidebar (N) > Shape Manifold. Scripts: bpy.ops.object.shape_manifold_*
or the module shape_manifold_addon.api.
"""

bl_info = {
    "name": "Shape Manifold",
    "author": "Shape Manifold contributors",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > Shape Manifold",
    "description": "Rotation-aware interpolation of pose shape keys through a 2D shape domain, baked to shape keys",
    "category": "Animation",
    "support": "COMMUNITY",
    "warning": "Its compiled core is built for Python 3.11 on Linux x86_64 (Blender 4.1 to 5.0, or a Blender "
               "running the system's Python 3.11): see the README",
}

import bpy  # noqa: E402
from bpy.app.handlers import persistent  # noqa: E402

from . import operators, panels, path_editor, properties  # noqa: E402

# Registered in this order, unregistered in reverse.
classes = properties.classes + operators.classes + path_editor.classes + panels.classes


@persistent
def _forget_manifolds(*_args):
    """A loaded file has other objects: drop the session's keyframes and manifolds (rebuilt on demand)."""
    from .session import session
    session.clear()
    _released_while_saving.clear()   # names of the file that was open


@persistent
def _release_previews_when_editing(_scene, depsgraph):
    """An object that leaves Object Mode (Edit Mode, Sculpt Mode) gives its preview pin back, so that the
    edits go to the artist's active key, not to the preview key, which the add-on rewrites."""
    from . import baking
    editing = []
    for update in depsgraph.updates:
        obj = getattr(update.id, "original", None)
        if (isinstance(obj, bpy.types.Object) and obj.type == 'MESH' and obj.mode != 'OBJECT'
                and obj.shape_manifold.preview_pinned):
            editing.append(obj)
    if editing:
        baking.release_previews(editing)


@persistent
def _notice_changes(_scene, depsgraph):
    """Blender updated data: the keyframes of the objects it touched are read again when next needed."""
    from .session import session
    session.changed(depsgraph)


@persistent
def _notice_undo(*_args):
    from .session import session
    session.everything_changed()


@persistent
def _release_previews_on_the_timeline(scene, *_args):
    """The timeline moved: a preview shown alone gives way to the object's own keys and bake, so that they
    play as keyed and baked, and its key goes once Blender is back in its loop (_remove_released_previews).
    Not while a render job runs: its frame changes come from the render's thread, which must not write data
    the viewport reads."""
    if bpy.app.is_job_running('RENDER'):
        return
    from . import baking
    if baking.release_previews(scene.objects) or baking.released_previews(scene.objects):
        if not bpy.app.timers.is_registered(_remove_released_previews):
            bpy.app.timers.register(_remove_released_previews, first_interval=0.0)


def _remove_released_previews():
    """Removes the preview keys a timeline move released (the next preview adds one again), so that an
    export writes none. A timer, not the frame change itself: what changed the frame (an exporter stepping
    through an animation) may hold the keys it reads. Runs once, after any render job, whose thread reads them."""
    if bpy.app.is_job_running('RENDER'):
        return 1.0
    from . import baking
    baking.remove_previews(baking.released_previews(bpy.data.objects))
    return None


# Previews taken out while a file is written (save_pre), shown again once it is (save_post, or a timer
# after a save that failed, which calls no save_post).
_released_while_saving = []


@persistent
def _release_previews_in_saved_files(*_args):
    """A saved file plays its keys and bakes as keyed and baked, also in a Blender without the add-on, and
    exports no preview: it holds no preview key."""
    from . import baking
    _repin_previews_after_saving()
    _released_while_saving[:] = baking.remove_previews_for_saving(bpy.data.objects)
    if _released_while_saving and not bpy.app.timers.is_registered(_repin_previews_after_saving):
        bpy.app.timers.register(_repin_previews_after_saving, first_interval=0.0)


@persistent
def _repin_previews_after_saving(*_args):
    """Shows again what _release_previews_in_saved_files took out (once); as a timer, runs once."""
    from . import baking
    hidden = list(_released_while_saving)
    _released_while_saving.clear()
    baking.restore_previews(hidden)
    return None


# (handler list, function) pairs, appended at registration and removed in reverse.
_HANDLERS = (("load_post", _forget_manifolds), ("depsgraph_update_post", _notice_changes),
             ("depsgraph_update_post", _release_previews_when_editing),
             ("undo_post", _notice_undo), ("redo_post", _notice_undo),
             ("frame_change_pre", _release_previews_on_the_timeline), ("save_pre", _release_previews_in_saved_files),
             ("save_post", _repin_previews_after_saving))


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    properties.register_properties()
    from . import core
    core.register_previews()
    for name, function in _HANDLERS:
        getattr(bpy.app.handlers, name).append(function)
    bpy.types.VIEW3D_MT_object_animation.append(panels.draw_in_object_animation_menu)


def unregister():
    bpy.types.VIEW3D_MT_object_animation.remove(panels.draw_in_object_animation_menu)
    for name, function in reversed(_HANDLERS):
        handlers = getattr(bpy.app.handlers, name)
        if function in handlers:
            handlers.remove(function)
    from . import core
    core.unregister_previews()
    properties.unregister_properties()
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)

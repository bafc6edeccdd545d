"""Everything the add-on keeps for the length of a Blender session, in one registry: the keyframes read
per object, the manifolds built from them, the panel pictures, the running bakes, the path editor, the
slider's preview thread and the import of the shape_manifold package.
Nothing here is saved with the file or holds Blender data; a loaded file starts a clean registry.

The keyframes of an object are read from Blender once and used until Blender reports a change to the
object, its mesh or its shape keys (the depsgraph's updates, an undo or redo); the add-on's own writes
(preview and bake keys) are not such a change. A script that writes coordinates with foreach_set calls
mesh.update() afterwards, as Blender needs for its own drawing too.
"""

import contextlib
import weakref


class Session:
    """The add-on's state; one instance, `session`, below."""

    def __init__(self):
        self.keyframes = {}          # object name -> keyframe_input.Keyframes, the last read
        self.entries = {}            # object name -> core.Entry, the manifold built from them
        self.previews = None         # bpy.utils.previews collection of the panel pictures (None headless)
        self.picture_generation = 0  # makes each new panel picture's name unique
        self.quiet = False           # the add-on sets the path position itself: no preview from its update
        self.bake_jobs = weakref.WeakSet()   # bake_job.BakeJob whose thread may still run
        self.bakes_in_progress = set()       # names of the objects a panel bake is solving or writing
        self.editor_state = None     # path_state.EditorState of the running path editor
        self.position_previews = None   # preview_job.PreviewJob of the Path Position slider (with a window)
        self.preview_jobs = weakref.WeakSet()   # every preview_job.PreviewJob alive (slider's, path editor's)
        self.overlay_batches = {}    # id(editor state) -> (static version, GPU batches, labels)
        self.native_import = None    # (module, error, source) of native.py's import, once attempted
        self._own = None             # (object name, data pointers) whose own writes are being absorbed

    def clear(self):
        """Forgets every object's keyframes, manifold and picture (a new file, or unregistering)."""
        self.keyframes.clear()
        self.entries.clear()
        self.bakes_in_progress.clear()   # a bake of the file that was open writes nothing into this one
        self.drop_position_previews()   # its objects may be another file's now
        if self.previews is not None:
            self.previews.clear()

    # -- noticing changes -------------------------------------------------------------------------

    def current_keyframes(self, obj, names):
        """The object's keyframes as last read, if they are `names` and Blender reported no change since;
        else None (read them again)."""
        notice_pending_changes()
        value = self.keyframes.get(obj.name)
        if value is None or not value.current or value.chosen != tuple(names) or not value.read_from(obj):
            return None
        return value

    def changed(self, depsgraph):
        """depsgraph_update_post: the keyframes of objects whose geometry (mesh, shape keys) Blender updated
        are read again."""
        for update in depsgraph.updates:
            original = update.id.original
            if original is None or not update.is_updated_geometry:   # settings, transforms: not the keyframes
                continue
            pointer = original.as_pointer()
            if self._own is not None and (original.name == self._own[0] or pointer in self._own[1]):
                continue
            for name, value in self.keyframes.items():
                if name == original.name or pointer in value.source:
                    value.current = False

    def everything_changed(self):
        """An undo or redo may have changed any data: every object's keyframes are read again, and a slider
        preview still being solved is not written over what it restored."""
        for value in self.keyframes.values():
            value.current = False
        self.drop_position_previews()

    def drop_position_previews(self):
        """A Path Position preview still waiting or being solved is never written (something else wrote or
        removed the preview key since it was asked for)."""
        if self.position_previews is not None:
            self.position_previews.invalidate()

    def wait_for_previews(self):
        """Until no preview job solves: before the manifolds they solve on change (Quality)."""
        for job in list(self.preview_jobs):
            job.wait()

    @contextlib.contextmanager
    def own_writes(self, obj):
        """Around the add-on's own writes to an object (preview and bake keys): changes pending before
        them still count, the writes themselves do not."""
        from . import keyframe_input
        notice_pending_changes()
        try:
            yield
        finally:
            self._own = (obj.name, keyframe_input.data_pointers(obj))
            try:
                notice_pending_changes()
            finally:
                self._own = None


def notice_pending_changes():
    """Evaluates the depsgraph now, so that depsgraph_update_post reports what changed so far."""
    import bpy
    try:
        bpy.context.evaluated_depsgraph_get()
    except (AttributeError, RuntimeError):   # no view layer to evaluate here: nothing can be trusted
        session.everything_changed()


session = Session()

"""Operators: every action of the add-on, usable from the panel and from scripts
(bpy.ops.object.shape_manifold_*). Each acts on the object named by `object_name`, or on the active
object when it is empty. Bad input is reported with self.report({'ERROR'}, ...) and changes nothing.
numpy and the native module are imported only when an operator runs."""

import bpy
from bpy.props import BoolProperty, CollectionProperty, FloatProperty, StringProperty

from .properties import ShapeManifoldPathPoint
from .session import session


# Script-facing operator arguments stay out of the Adjust Last Operation panel and are not remembered.
SCRIPT_ONLY = {'HIDDEN', 'SKIP_SAVE'}


def _object_name_property():
    return StringProperty(name="Object", description="Object to act on (empty: the active object)", default="",
                          options=SCRIPT_ONLY)


def _target(operator, context):
    name = operator.object_name
    if name:
        obj = bpy.data.objects.get(name)
        if obj is None:
            from .core import UserError
            raise UserError(f"There is no object named '{name}'")
        return obj
    return context.active_object


def _run(operator, context, action):
    """Runs action(obj); a UserError becomes an error report and CANCELLED (no undo step)."""
    from .core import UserError
    try:
        obj = _target(operator, context)
        message = action(obj)
    except UserError as error:
        operator.report({'ERROR'}, str(error))
        return {'CANCELLED'}
    if message:
        operator.report({'INFO'}, message)
    return {'FINISHED'}


class OBJECT_OT_shape_manifold_sync_keys(bpy.types.Operator):
    """Update the keyframe list from the mesh's shape keys (new keys are chosen)"""
    bl_idname = "object.shape_manifold_sync_keys"
    bl_label = "Refresh Keyframe List"
    bl_options = {'REGISTER', 'UNDO'}

    object_name: _object_name_property()

    def execute(self, context):
        from . import core

        def action(obj):
            core.check_object(obj)
            core.sync_keyframes(obj)
        return _run(self, context, action)


class OBJECT_OT_shape_manifold_set_keyframes(bpy.types.Operator):
    """Choose exactly the given shape keys as keyframes"""
    bl_idname = "object.shape_manifold_set_keyframes"
    bl_label = "Set Keyframes"
    bl_options = {'REGISTER', 'UNDO'}

    object_name: _object_name_property()
    keyframes: CollectionProperty(type=bpy.types.PropertyGroup, name="Keyframes",
                                  description="Shape key names, as [{'name': 'Basis'}, ...]", options=SCRIPT_ONLY)

    def execute(self, context):
        from . import core
        names = [item.name for item in self.keyframes]
        return _run(self, context, lambda obj: core.set_keyframes(obj, names))


class OBJECT_OT_shape_manifold_build(bpy.types.Operator):
    """Build the shape manifold of the chosen keyframes and show its domain"""
    bl_idname = "object.shape_manifold_build"
    bl_label = "Build"
    bl_options = {'REGISTER', 'UNDO'}

    object_name: _object_name_property()
    force: BoolProperty(name="Force", description="Rebuild even if nothing changed since the last build",
                        default=True, options=SCRIPT_ONLY)

    def execute(self, context):
        from . import core

        def action(obj):
            entry = core.build(obj, force=self.force)
            for warning in [*core.topology_warnings(entry), core.fold_warning(entry)]:
                if warning:
                    self.report({'WARNING'}, warning)
            return core.built_summary(entry)
        return _run(self, context, action)


class OBJECT_OT_shape_manifold_reset_layout(bpy.types.Operator):
    """Forget keyframe points placed by hand and use the computed layout"""
    bl_idname = "object.shape_manifold_reset_layout"
    bl_label = "Reset Layout"
    bl_options = {'REGISTER', 'UNDO'}

    object_name: _object_name_property()

    def execute(self, context):
        from . import core

        def action(obj):
            core.check_object(obj)
            core.reset_layout(obj)
        return _run(self, context, action)


class OBJECT_OT_shape_manifold_set_path(bpy.types.Operator):
    """Set the path's points in the domain"""
    bl_idname = "object.shape_manifold_set_path"
    bl_label = "Set Path"
    bl_options = {'REGISTER', 'UNDO'}

    object_name: _object_name_property()
    points: CollectionProperty(type=ShapeManifoldPathPoint, name="Points",
                               description="Domain points, as [{'name': '', 'co': (x, y)}, ...]")
    closed: BoolProperty(name="Closed", description="The path returns to its first point", default=False)

    def execute(self, context):
        from . import core

        def action(obj):
            core.check_object(obj)
            core.set_path(obj, [tuple(point.co) for point in self.points], self.closed)
        return _run(self, context, action)


class OBJECT_OT_shape_manifold_path_through_keyframes(bpy.types.Operator):
    """Set the path through every keyframe's point, in shape-key order"""
    bl_idname = "object.shape_manifold_path_through_keyframes"
    bl_label = "Path Through Keyframes"
    bl_options = {'REGISTER', 'UNDO'}

    object_name: _object_name_property()
    closed: BoolProperty(name="Closed", description="Return to the first keyframe (a cycle)", default=False)

    def execute(self, context):
        from . import core
        return _run(self, context, lambda obj: core.path_through_keyframes(obj, closed=self.closed))


class OBJECT_OT_shape_manifold_clear_path(bpy.types.Operator):
    """Remove every point of the path"""
    bl_idname = "object.shape_manifold_clear_path"
    bl_label = "Clear Path"
    bl_options = {'REGISTER', 'UNDO'}

    object_name: _object_name_property()

    def execute(self, context):
        from . import core

        def action(obj):
            core.check_object(obj, require_keys=False)
            core.set_path(obj, [])
        return _run(self, context, action)


class OBJECT_OT_shape_manifold_preview(bpy.types.Operator):
    """Show the shape at a position along the path (in the preview shape key), without baking"""
    bl_idname = "object.shape_manifold_preview"
    bl_label = "Preview"
    bl_options = {'REGISTER', 'UNDO'}

    object_name: _object_name_property()
    position: FloatProperty(name="Path Position", description="0: the path's first point, 1: its last",
                            default=0.0, min=0.0, max=1.0, subtype='FACTOR')

    def execute(self, context):
        from . import core

        def action(obj):
            core.check_object(obj)
            core.preview_position(obj, self.position)
            core.set_path_position_quietly(obj, self.position)
        return _run(self, context, action)


class OBJECT_OT_shape_manifold_clear_preview(bpy.types.Operator):
    """Remove the preview shape key"""
    bl_idname = "object.shape_manifold_clear_preview"
    bl_label = "Clear Preview"
    bl_options = {'REGISTER', 'UNDO'}

    object_name: _object_name_property()

    def execute(self, context):
        from . import baking, core
        from .session import session

        def action(obj):
            core.check_object(obj)
            with session.own_writes(obj):
                baking.remove_preview_key(obj)
                obj.data.update()
        return _run(self, context, action)


class OBJECT_OT_shape_manifold_bake(bpy.types.Operator):
    """Bake the path into an animation: one shape key per frame (or a PC2 cache), replacing the previous
    bake. From the panel the frames are solved in the background (progress in the status bar, Esc cancels
    with nothing changed); from a script the call returns when the bake is written"""
    bl_idname = "object.shape_manifold_bake"
    bl_label = "Bake"
    bl_options = {'REGISTER', 'UNDO'}

    object_name: _object_name_property()

    def execute(self, context):
        from . import core
        window_manager = context.window_manager
        state = {"begun": False}

        def progress(done, total):
            if not state["begun"]:
                window_manager.progress_begin(0, total)
                state["begun"] = True
            window_manager.progress_update(done)

        def action(obj):
            count, start, written = core.bake(obj, progress=progress, scene=context.scene)
            return f"Baked {count} frames from frame {start}: {written}"
        try:
            return _run(self, context, action)
        finally:
            if state["begun"]:
                window_manager.progress_end()

    # No __init__: the job is set up in invoke (Blender 4.4 requires super().__init__ in any __init__).
    def invoke(self, context, event):
        from . import bake_job, core
        if context.window is None:
            return self.execute(context)
        try:
            obj = _target(self, context)
            if obj is not None and obj.name in session.bakes_in_progress:
                # A warning, not an error: an error's popup would take the Esc meant for the running bake.
                self.report({'WARNING'}, f"A bake of '{obj.name}' is already running: wait for it, or press Esc "
                                         "to cancel it")
                return {'CANCELLED'}
            plan = core.plan_bake(obj)
        except core.UserError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        self._job = bake_job.BakeJob(plan, core.solve_bake)
        session.bakes_in_progress.add(plan.object_name)
        window_manager = context.window_manager
        window_manager.progress_begin(0, self._job.total)
        self._timer = window_manager.event_timer_add(0.1, window=context.window)
        window_manager.modal_handler_add(self)
        self._show_progress(context)
        return {'RUNNING_MODAL'}

    def _show_progress(self, context):
        job = self._job
        context.window_manager.progress_update(job.done)
        if context.workspace is not None:
            context.workspace.status_text_set(f"Shape Manifold: baking, {job.done} of {job.total} frames solved "
                                              "(Esc cancels, nothing is changed until all are done)")

    def modal(self, context, event):
        job = self._job
        if event.type == 'ESC' and event.value == 'PRESS':
            job.cancel()
            self._end(context)
            self.report({'INFO'}, "Bake cancelled: nothing was changed")
            return {'CANCELLED'}
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}
        self._show_progress(context)
        if not job.finished:
            return {'PASS_THROUGH'}
        self._end(context)
        return self._write(context, job)

    def _write(self, context, job):
        from . import core
        obj = bpy.data.objects.get(job.plan.object_name)
        if job.error is not None:   # raised in the worker thread: reported here, never a traceback
            self.report({'ERROR'}, f"Bake failed, nothing was written: {job.error}")
            return {'CANCELLED'}
        try:
            if obj is None:
                raise core.UserError(f"'{job.plan.object_name}' is gone: nothing was written")
            count, start, written = core.write_bake(obj, job.plan, job.frames, scene=context.scene)
        except core.UserError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        self.report({'INFO'}, f"Baked {count} frames from frame {start}: {written}")
        return {'FINISHED'}

    def cancel(self, context):
        """Blender ends the bake itself (a file is opened or reverted, the window closes): nothing is written."""
        self._job.cancel()
        self._end(context)

    def _end(self, context):
        session.bakes_in_progress.discard(self._job.plan.object_name)
        window_manager = context.window_manager
        window_manager.event_timer_remove(self._timer)
        window_manager.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)


class OBJECT_OT_shape_manifold_clear_bake(bpy.types.Operator):
    """Remove the baked shape keys (and their animation) or the PC2 modifier, and the preview key; the user's keys stay"""
    bl_idname = "object.shape_manifold_clear_bake"
    bl_label = "Clear Bake"
    bl_options = {'REGISTER', 'UNDO'}

    object_name: _object_name_property()

    def execute(self, context):
        from . import core
        return _run(self, context, lambda obj: f"Removed {core.clear_bake(obj)} baked shape keys")


class OBJECT_OT_shape_manifold_set_scene_range(bpy.types.Operator):
    """Set the scene's frame range to the frames the bake fills"""
    bl_idname = "object.shape_manifold_set_scene_range"
    bl_label = "Set Scene Range"
    bl_options = {'REGISTER', 'UNDO'}

    object_name: _object_name_property()

    def execute(self, context):
        from . import core

        def action(obj):
            core.check_object(obj)
            return core.fit_scene_range(context.scene, *core.planned_range(obj, context.scene))
        return _run(self, context, action)


class OBJECT_OT_shape_manifold_save_picture(bpy.types.Operator):
    """Save the picture of the domain, with the path, as a PNG"""
    bl_idname = "object.shape_manifold_save_picture"
    bl_label = "Save Domain Picture"
    bl_options = {'REGISTER'}

    object_name: _object_name_property()
    filepath: StringProperty(name="File", description="PNG file to write", default="//domain.png",
                             subtype='FILE_PATH')
    size: bpy.props.IntProperty(name="Size", description="Width and height in pixels", default=512, min=64,
                                max=4096)

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {'RUNNING_MODAL'}

    def execute(self, context):
        from . import core
        return _run(self, context, lambda obj: f"Saved {core.save_picture(obj, bpy.path.abspath(self.filepath), self.size)}")


classes = (
    OBJECT_OT_shape_manifold_sync_keys,
    OBJECT_OT_shape_manifold_set_keyframes,
    OBJECT_OT_shape_manifold_build,
    OBJECT_OT_shape_manifold_reset_layout,
    OBJECT_OT_shape_manifold_set_path,
    OBJECT_OT_shape_manifold_path_through_keyframes,
    OBJECT_OT_shape_manifold_clear_path,
    OBJECT_OT_shape_manifold_preview,
    OBJECT_OT_shape_manifold_clear_preview,
    OBJECT_OT_shape_manifold_bake,
    OBJECT_OT_shape_manifold_clear_bake,
    OBJECT_OT_shape_manifold_set_scene_range,
    OBJECT_OT_shape_manifold_save_picture,
)

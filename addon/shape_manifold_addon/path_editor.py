"""The path editor: a modal operator over the 3D Viewport (needs a window). It draws the domain as an
overlay, edits the path with the mouse and keys, and shows the shape under the cursor live through the
preview shape key. The editing logic lives in path_state.py and is tested headless.

The shape under the cursor is solved on a worker thread (preview_job.py) and written when it is done,
so a mesh whose preview takes longer than a mouse move keeps Blender responsive.

Left click adds a point, clicking on the curve inserts one, dragging moves a path point or a keyframe
(moving a keyframe re-lays out and rebuilds the manifold), Backspace removes the last point, C opens or
closes the path, Enter finishes (the path is stored on the object), Esc cancels and restores the path,
the keyframe points and the preview as they were.
"""

import bpy
import numpy as np
from bpy.props import StringProperty

from .session import session

PASS_THROUGH_EVENTS = {'MIDDLEMOUSE', 'WHEELUPMOUSE', 'WHEELDOWNMOUSE', 'WHEELINMOUSE', 'WHEELOUTMOUSE',
                       'TRACKPADPAN', 'TRACKPADZOOM', 'MOUSEROTATE', 'NDOF_MOTION', 'TIMER', 'TIMER_REPORT',
                       'WINDOW_DEACTIVATE', 'INBETWEEN_MOUSEMOVE'}
PREVIEW_POLL_SECONDS = 0.02   # how often the editor looks for a finished preview while nothing else happens


def active_state():
    """The EditorState of the running path editor (None when none runs): for tests and tools."""
    return session.editor_state


def _window_region(area):
    return next((region for region in area.regions if region.type == 'WINDOW'), None)


class VIEW3D_OT_shape_manifold_edit_path(bpy.types.Operator):
    """Draw and edit the path in the domain over the viewport, previewing the shape under the cursor"""
    bl_idname = "view3d.shape_manifold_edit_path"
    bl_label = "Edit Path"
    bl_options = {'REGISTER', 'UNDO'}

    object_name: StringProperty(name="Object", description="Object to act on (empty: the active object)",
                                default="", options={'HIDDEN', 'SKIP_SAVE'})

    @classmethod
    def poll(cls, context):
        return context.area is not None and context.area.type == 'VIEW_3D' and context.window is not None

    # No __init__: state is set up in invoke (Blender 4.4 requires super().__init__ in any __init__).
    def invoke(self, context, event):
        from . import baking, blender_mesh, core, overlay, path_state, preview_job
        obj = bpy.data.objects.get(self.object_name) if self.object_name else context.active_object
        try:
            core.check_object(obj)
            core.check_writable(obj, "the editor's preview")
            entry = core.build(obj)
            spline = core.spline(obj)
            sequence = core.keyframe_sequence(obj, entry)
        except core.UserError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        self._object_name = obj.name
        self._area = context.area
        self._region = _window_region(context.area)
        if self._region is None:
            self.report({'ERROR'}, "The 3D Viewport has no main region")
            return {'CANCELLED'}
        settings = obj.shape_manifold
        key = obj.data.shape_keys
        preview = baking.preview_block(obj)
        self._saved = {
            "overrides": {item.name: (tuple(item.point), item.override, item.has_point) for item in settings.keyframes},
            "show_only": obj.show_only_shape_key,
            "active": key.key_blocks[obj.active_shape_key_index].name if len(key.key_blocks) else None,
            "preview": None if preview is None else (blender_mesh.key_positions(preview), preview.value),
        }
        # Show the preview key alone while editing: the user's key values stay as they are.
        block = baking.ensure_preview_block(obj)
        obj.active_shape_key_index = key.key_blocks.find(block.name)
        obj.show_only_shape_key = True
        self._entry = entry
        self._state = path_state.EditorState(
            spline, entry.keyframe_points, entry.names, entry.outline, entry.tessellation_points,
            entry.tessellation_triangles, entry.control_triangles,
            path_state.overlay_rect(self._region.width, self._region.height),
            None if sequence is None else core.path_drawing(obj, entry), labels=entry.labels())
        self._state.area_pointer = self._area.as_pointer()
        self._state.object_name, self._state.display_before = obj.name, (self._saved["show_only"], self._saved["active"])
        self._region_size = (self._region.width, self._region.height)
        session.editor_state = self._state
        self._handle = bpy.types.SpaceView3D.draw_handler_add(overlay.draw, (self._state,), 'WINDOW', 'POST_PIXEL')
        self._area.header_text_set(self._state.header_text())
        if context.workspace is not None:
            context.workspace.status_text_set(path_state.HELP)
        session.drop_position_previews()   # a slider preview still solving must not overwrite ours
        self._previews = preview_job.PreviewJob()
        session.preview_jobs.add(self._previews)
        self._finished = False
        self._timer = context.window_manager.event_timer_add(PREVIEW_POLL_SECONDS, window=context.window)
        context.window_manager.modal_handler_add(self)
        self._area.tag_redraw()
        return {'RUNNING_MODAL'}

    # -- helpers --------------------------------------------------------------------------------------
    def _object(self):
        return bpy.data.objects.get(self._object_name)

    def _pixel(self, event):
        return (event.mouse_x - self._region.x, event.mouse_y - self._region.y)

    def _preview(self, point):
        """Asks for the shape at a domain point; _show_finished_preview writes it once solved."""
        import numpy as np
        from . import core
        entry, point = self._entry, np.array(point, dtype=np.float64)   # a copy: the hover point moves on
        self._previews.request(lambda: core.solve_preview(entry, point))

    def _show_finished_preview(self, obj):
        """Writes the newest solved preview into the preview key; whether there was one."""
        from . import core
        result = self._previews.take()
        if result is None:
            return False
        if isinstance(result.error, (core.UserError, ValueError, RuntimeError)):
            self._state.message = str(result.error)
        elif result.error is not None:
            raise result.error
        else:
            core.write_preview(obj, result.value[0])
            self._state.preview_ms = 1000.0 * result.seconds
        return True

    def _keyframe_moved(self, obj, index, point):
        from . import core
        name = self._state.names[index]
        self._previews.invalidate()   # previews of the old manifold are not this one's
        try:
            entry = core.move_keyframe_point(obj, name, point)
        except core.UserError as error:
            self.report({'WARNING'}, str(error))
            self._state.message = f"Keyframe not moved: {error}"
            self._state.keyframe_points[index] = self._entry.keyframe_points[index]
            return
        self._entry = entry
        self._state.message = ""
        self._state.set_domain(entry.keyframe_points, entry.outline, entry.tessellation_points,
                               entry.tessellation_triangles, entry.control_triangles)
        if self._state.sequence_curve is not None:   # the path through keyframes follows the moved one
            self._state.sequence_curve = np.asarray(core.path_drawing(obj, entry), dtype=np.float64)

    def cancel(self, context):
        """Blender ends the editor itself (a file loaded, the area closed): cleans up as Esc does, as far as
        what it touched still exists (the thread, the timer and the draw handler go first)."""
        try:
            self._finish(context, self._object(), cancelled=True)
        except (ReferenceError, RuntimeError, AttributeError):
            pass

    def _finish(self, context, obj, cancelled):
        from . import baking, core
        if self._finished:   # modal() cleans up after an error in here too
            return
        self._finished = True
        self._previews.stop()
        context.window_manager.event_timer_remove(self._timer)
        session.editor_state = None
        bpy.types.SpaceView3D.draw_handler_remove(self._handle, 'WINDOW')
        from . import overlay
        overlay.forget(self._state)
        self._area.header_text_set(None)
        if context.workspace is not None:
            context.workspace.status_text_set(None)
        self._area.tag_redraw()
        if obj is None:
            return
        settings = obj.shape_manifold
        if cancelled:
            for item in settings.keyframes:
                if item.name in self._saved["overrides"]:
                    item.point, item.override, item.has_point = self._saved["overrides"][item.name]
        else:
            core.set_path(obj, self._state.path_points(), self._state.spline.closed)
        # Enter keeps showing the new path's shape (at the Path Position), pinned as the slider pins it
        # until the timeline moves; Esc restores the preview key.
        shown = not cancelled and self._show_path_position(obj)
        if not shown:
            self._restore_preview(obj)
        obj.show_only_shape_key = self._saved["show_only"]
        blocks = obj.data.shape_keys.key_blocks
        if self._saved["active"] in blocks:
            obj.active_shape_key_index = blocks.find(self._saved["active"])
        if shown:
            baking.pin_preview(obj)
        obj.data.update()
        try:
            core.build(obj)
            core.update_picture(obj)
        except core.UserError:
            pass

    def _show_path_position(self, obj):
        """Previews the stored path at its Path Position; False when there is nothing to show."""
        from . import core
        try:
            core.preview_position(obj)
        except (core.UserError, ValueError, RuntimeError):
            return False
        return True

    def _restore_preview(self, obj):
        """The preview key as it was before editing (removed if there was none)."""
        from . import baking, blender_mesh
        saved = self._saved["preview"]
        with session.own_writes(obj):
            if saved is None:
                baking.remove_preview_key(obj)
                return
            block = baking.ensure_preview_block(obj)
            blender_mesh.set_key_positions(block, saved[0])
            block.value = saved[1]

    # -- events ---------------------------------------------------------------------------------------
    def modal(self, context, event):
        obj = self._object()
        if obj is None or obj.data.shape_keys is None:
            self._finish(context, obj, cancelled=True)
            self.report({'ERROR'}, "The object of the path editor is gone")
            return {'CANCELLED'}
        try:
            return self._modal(context, event, obj)
        except Exception as error:  # never leave a dangling draw handler
            self._finish(context, obj, cancelled=True)
            self.report({'ERROR'}, f"Path editor stopped: {error}")
            raise

    def _modal(self, context, event, obj):
        state = self._state
        if (self._region.width, self._region.height) != self._region_size:
            from . import path_state
            self._region_size = (self._region.width, self._region.height)
            state.fit(path_state.overlay_rect(*self._region_size))
        if self._show_finished_preview(obj):
            self._area.header_text_set(state.header_text())
            self._area.tag_redraw()
        pixel = self._pixel(event)
        kind, value = event.type, event.value
        result = {'RUNNING_MODAL'}
        if kind in PASS_THROUGH_EVENTS:
            return {'PASS_THROUGH'}
        if kind == 'MOUSEMOVE':
            what = state.move(pixel)
            if what in ('hover', 'drag_path'):
                self._preview(state.hover)
            result = {'RUNNING_MODAL'} if state.drag is not None else {'PASS_THROUGH'}
        elif kind == 'LEFTMOUSE' and value == 'PRESS':
            what = state.press(pixel, move_keyframe=event.ctrl)
            if what is None:
                return {'PASS_THROUGH'}
            if what in ('add', 'insert'):
                state.hover = state.path_points()[state.drag[1]]
            if what in ('add', 'insert', 'add_keyframe'):
                self._preview(state.hover)
        elif kind == 'LEFTMOUSE' and value == 'RELEASE':
            moved = state.release(pixel)
            if moved is not None:
                self._keyframe_moved(obj, moved[1], moved[2])
        elif kind == 'Z' and event.ctrl:
            # Path edits are undone here, never by Blender's global undo while the editor runs.
            if value == 'PRESS' and event.shift:
                state.redo()
            elif value == 'PRESS':
                state.undo()
        elif kind in ('RIGHTMOUSE', 'X', 'DEL') and value == 'PRESS':
            if not state.delete_at(pixel) and not state.inside(pixel):
                return {'PASS_THROUGH'}
        elif kind == 'BACK_SPACE' and value == 'PRESS':
            state.remove_last()
        elif kind == 'C' and value == 'PRESS':
            state.toggle_closed()
        elif kind in ('RET', 'NUMPAD_ENTER') and value == 'PRESS':
            self._finish(context, obj, cancelled=False)
            self.report({'INFO'}, f"Path of {state.spline.point_count} points stored")
            return {'FINISHED'}
        elif kind == 'ESC' and value == 'PRESS':
            self._finish(context, obj, cancelled=True)
            return {'CANCELLED'}
        elif kind in ('LEFTMOUSE', 'RIGHTMOUSE', 'X', 'DEL'):
            pass
        elif value == 'PRESS' and not state.inside(pixel):
            return {'PASS_THROUGH'}
        self._area.header_text_set(state.header_text())
        self._area.tag_redraw()
        return result


classes = (VIEW3D_OT_shape_manifold_edit_path,)

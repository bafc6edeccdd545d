"""The sidebar panel of the 3D Viewport (its own "Shape Manifold" tab): keyframes and manifold options,
the domain picture, the path, the bake."""

import textwrap

import bpy

CATEGORY = "Shape Manifold"
ICON_UNIT_PX = 20    # template_icon's scale unit (one UI unit) at UI scale 1
PANEL_MARGIN_PX = 30  # the sub-panel's margins and the region's scroll bar at UI scale 1


def _wrapped(layout, text, width_px, icon='NONE'):
    chars = max(int(width_px / 7), 24)
    first = True
    for paragraph in text.split("\n"):
        for line in textwrap.wrap(paragraph, chars) or [""]:
            layout.label(text=line, icon=icon if first else 'BLANK1')
            first = False


def _native_status():
    from . import native
    return native.status()


def _usable(context):
    obj = context.active_object
    return obj is not None and obj.type == 'MESH' and obj.mode != 'EDIT' and _native_status()[0]


class OBJECT_UL_shape_manifold_keyframes(bpy.types.UIList):
    """The mesh's shape keys with a checkbox each: which are keyframes."""

    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index=0, flt_flag=0):
        row = layout.row(align=True)
        row.prop(item, "use", text="")
        row.label(text=item.name, icon='SHAPEKEY_DATA')
        if item.override:
            row.label(text="", icon='PINNED')


class VIEW3D_PT_shape_manifold(bpy.types.Panel):
    """Shape Manifold: shape keys in, a 2D domain of shapes, a baked animation out."""
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = CATEGORY
    bl_label = "Shape Manifold"

    def draw(self, context):
        layout = self.layout
        ok, message = _native_status()
        if not ok:
            box = layout.box()
            box.label(text="The native module could not be loaded", icon='ERROR')
            _wrapped(box.column(align=True), message, context.region.width)
            return
        obj = context.active_object
        if obj is None or obj.type != 'MESH':
            layout.label(text="Select a mesh with pose shape keys", icon='INFO')
            return
        if obj.mode == 'EDIT':
            layout.label(text="Switch to Object Mode", icon='INFO')
            return
        if obj.data.shape_keys is None:
            _wrapped(layout.column(align=True), "This mesh has no shape keys: add one per pose (at least 3, "
                     "the Basis counts).", context.region.width, icon='INFO')
            return
        from . import core
        chosen = len(core.chosen_keyframes(obj))
        entry = core.current_entry(obj)
        layout.label(text=f"{chosen} keyframes, {'built' if entry is not None else 'not built'}",
                     icon='CHECKMARK' if entry is not None else 'DOT')
        if entry is not None and entry.twins:   # a row of its own: never cut when narrow
            copies = len(entry.twins)
            layout.label(text=f"{chosen - copies} shapes ({copies} {'copies' if copies > 1 else 'copy'})",
                         icon='DUPLICATE')


class _SubPanel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = CATEGORY
    bl_parent_id = "VIEW3D_PT_shape_manifold"

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return _usable(context) and obj.data.shape_keys is not None


class VIEW3D_PT_shape_manifold_keyframes(_SubPanel, bpy.types.Panel):
    bl_label = "Keyframes"

    def draw(self, context):
        from . import core
        layout = self.layout
        obj = context.active_object
        settings = obj.shape_manifold
        if not core.keyframes_in_sync(obj):
            column = layout.column(align=True)
            column.label(text="Shape keys changed" if len(settings.keyframes) else "All keys are keyframes",
                         icon='INFO')
            column.operator("object.shape_manifold_sync_keys", text="Refresh", icon='FILE_REFRESH')
        layout.template_list("OBJECT_UL_shape_manifold_keyframes", "", settings, "keyframes", settings,
                             "active_keyframe", rows=4)
        column = layout.column(align=True)
        column.label(text="Layout")
        column.prop(settings, "layout_method", text="")
        column.prop(settings, "neighbours")
        column.prop(settings, "relax_layout")
        column = layout.column(align=True)
        column.label(text="Interpolation")
        column.row(align=True).prop(settings, "interpolation", expand=True)
        if settings.interpolation == 'PROGRESSIVE':
            column.prop(settings, "progressive_steps")
        column.prop(settings, "domain_tessellation")
        layout.operator("object.shape_manifold_build", icon='MESH_GRID')


class VIEW3D_PT_shape_manifold_domain(_SubPanel, bpy.types.Panel):
    bl_label = "Domain"

    def draw(self, context):
        from . import core
        layout = self.layout
        obj = context.active_object
        entry = core.current_entry(obj)
        if entry is None:
            layout.label(text="Build to see the domain", icon='INFO')
            return
        if entry.picture_icon:
            ui_scale = context.preferences.system.ui_scale
            scale = max((context.region.width / ui_scale - PANEL_MARGIN_PX) / ICON_UNIT_PX, 4.0)
            layout.template_icon(icon_value=entry.picture_icon, scale=scale)
            core.fit_picture(context.active_object, scale * ICON_UNIT_PX * ui_scale)
        if entry.message:
            _wrapped(layout.column(align=True), entry.message, context.region.width, icon='ERROR')
        for warning in (core.fold_warning(entry), core.outside_warning(entry)):
            if warning:
                _wrapped(layout.column(align=True), warning, context.region.width, icon='ERROR')
        row = layout.row(align=True)
        row.operator("object.shape_manifold_reset_layout", icon='LOOP_BACK')
        row.operator("object.shape_manifold_save_picture", text="", icon='IMAGE_DATA')


class VIEW3D_PT_shape_manifold_path(_SubPanel, bpy.types.Panel):
    bl_label = "Path"

    def draw(self, context):
        layout = self.layout
        settings = context.active_object.shape_manifold
        layout.operator("view3d.shape_manifold_edit_path", icon='CURVE_BEZCURVE')
        row = layout.row(align=True)
        row.operator("object.shape_manifold_path_through_keyframes", text="Through Keyframes", icon='IPO_LINEAR')
        row.operator("object.shape_manifold_clear_path", text="", icon='X')
        visits = len(settings.path_keys)   # label and checkbox on rows of their own: never cut when narrow
        layout.label(text=f"Through {visits} keyframes" if visits else f"{len(settings.path_points)} points")
        layout.prop(settings, "path_closed")
        layout.prop(settings, "path_position", slider=True)
        layout.operator("object.shape_manifold_clear_preview", icon='HIDE_ON')


def _draw_key_frames(layout, obj):
    """The frame of each key of the path through keyframes (and of a closed path's return to its first),
    each under its key's name as it is now (a key renamed since the path was made under its new name)."""
    from . import core
    settings = obj.shape_manifold
    if not len(settings.path_keys):
        layout.label(text="Use Through Keyframes to time its keys", icon='INFO')
        return
    column = layout.column(align=True)
    for item, name in zip(settings.path_keys, core.path_visits(obj)):
        column.prop(item, "frame", text=name)
    if settings.path_closed:
        column.prop(settings, "return_frame")


class VIEW3D_PT_shape_manifold_bake(_SubPanel, bpy.types.Panel):
    bl_label = "Bake"

    def draw(self, context):
        from . import core
        layout = self.layout
        obj = context.active_object
        settings = obj.shape_manifold
        layout.prop(settings, "frame_range", expand=True)
        column = layout.column(align=True)
        if settings.frame_range == 'CUSTOM' and settings.frame_mode == 'KEY_FRAMES':
            column.prop(settings, "frame_mode", text="")
            _draw_key_frames(layout, obj)
        elif settings.frame_range == 'CUSTOM':
            column.prop(settings, "start_frame")
            column.prop(settings, "frame_mode", text="")
            column.prop(settings, "frame_count" if settings.frame_mode == 'COUNT' else "frames_per_segment")
        else:
            scene = context.scene
            column.label(text=f"Frames {scene.frame_start} .. {scene.frame_end}")
        options = layout.column()
        options.use_property_split = True      # labels in their own column: never cut at narrow widths
        options.use_property_decorate = False
        if settings.frame_range == 'SCENE' or settings.frame_mode == 'COUNT':
            options.prop(settings, "spacing")
        ease = options.row()
        ease.active = not settings.path_closed
        ease.prop(settings, "ease_ends")
        speed = options.row()
        speed.active = len(settings.path_keys) > 0   # a free path has no keys to move through
        speed.prop(settings, "key_speed")
        options.prop(settings, "reconstruction")
        options.prop(settings, "output")
        if settings.output == 'PC2':
            options.prop(settings, "cache_filepath", text="File")
        start, count = core.planned_range(obj, context.scene)
        column = layout.column(align=True)
        column.label(text=f"Frames {start} .. {start + count - 1}")
        column.operator("object.shape_manifold_set_scene_range", text="Set Scene Range", icon='TIME')
        layout.prop(settings, "set_scene_range", text="Fit Scene After Bake")
        row = layout.row(align=True)
        row.scale_y = 1.4
        row.operator("object.shape_manifold_bake", icon='RENDER_ANIMATION')
        row.operator("object.shape_manifold_clear_bake", text="", icon='TRASH')
        if settings.baked_count:
            layout.label(text=f"Baked: {settings.baked_count} frames from {settings.baked_start}", icon='CHECKMARK')


class VIEW3D_MT_shape_manifold(bpy.types.Menu):
    """The add-on's operators under Object > Animation, where menu search (F3) finds them"""
    bl_label = "Shape Manifold"

    OPERATORS = ("object.shape_manifold_build", "view3d.shape_manifold_edit_path",
                 "object.shape_manifold_path_through_keyframes", "object.shape_manifold_preview",
                 "object.shape_manifold_bake", "object.shape_manifold_clear_bake",
                 "object.shape_manifold_set_scene_range", "object.shape_manifold_save_picture")

    def draw(self, context):
        for idname in self.OPERATORS:
            self.layout.operator(idname)


def draw_in_object_animation_menu(menu, context):
    """Appended to Object > Animation (VIEW3D_MT_object_animation)."""
    menu.layout.menu(VIEW3D_MT_shape_manifold.__name__)


classes = (
    VIEW3D_MT_shape_manifold,
    OBJECT_UL_shape_manifold_keyframes,
    VIEW3D_PT_shape_manifold,
    VIEW3D_PT_shape_manifold_keyframes,
    VIEW3D_PT_shape_manifold_domain,
    VIEW3D_PT_shape_manifold_path,
    VIEW3D_PT_shape_manifold_bake,
)

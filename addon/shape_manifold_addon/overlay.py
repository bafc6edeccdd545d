"""GPU drawing of the path editor's overlay. Reached only from a draw handler of a 3D Viewport, so only
with a window (creating a GPU shader in background mode raises). Uses only the 'UNIFORM_COLOR' built-in
shader (valid from 3.4 through 5.x), gpu.state instead of bgl, and blf.size without the dpi argument
where Blender allows it."""

from .session import session


def _font_size(font_id, size):
    import blf
    try:
        blf.size(font_id, size)
    except TypeError:  # Blender < 3.4 wants the dpi too
        blf.size(font_id, size, 72)


def _batches(shader, triangle_lists):
    from gpu_extras.batch import batch_for_shader
    return [(tuple(color), batch_for_shader(shader, 'TRIS', {"pos": vertices.astype("float32").tolist()}))
            for color, vertices in triangle_lists if len(vertices)]


def draw(state):
    """Draw callback (POST_PIXEL) for path_state.EditorState `state`."""
    import blf
    import bpy
    import gpu

    area = bpy.context.area
    if state.area_pointer is not None and (area is None or area.as_pointer() != state.area_pointer):
        return
    shader = gpu.shader.from_builtin('UNIFORM_COLOR')
    cache = session.overlay_batches
    cached = cache.get(id(state))
    if cached is None or cached[0] != state.static_version:
        static, labels = state.static_lists()
        cache.clear()
        cached = cache[id(state)] = (state.static_version, _batches(shader, static), labels)
    _, static_batches, labels = cached
    gpu.state.blend_set('ALPHA')
    shader.bind()
    for color, batch in static_batches + _batches(shader, state.dynamic_lists()):
        shader.uniform_float("color", color)
        batch.draw(shader)
    gpu.state.blend_set('NONE')

    from . import native
    style = native.module().domain_scene.STYLES["labels"]
    font_id = 0
    _font_size(font_id, round(style.size))
    blf.color(font_id, *style.color, 1.0)
    for x, y, text in labels:
        blf.position(font_id, x, y, 0)
        blf.draw(font_id, text)
    x, y, width, height = state.rect
    if state.message:
        blf.color(font_id, 1.0, 0.55, 0.4, 1.0)
        blf.position(font_id, x + 6, y + 6, 0)
        blf.draw(font_id, state.message)


def forget(state):
    """Drops the cached batches of a finished editor."""
    session.overlay_batches.pop(id(state), None)

"""The path editor's state and its reaction to mouse and keys, without Blender: the modal operator
(path_editor.py) feeds it region pixel coordinates and carries out what it returns; the overlay
(overlay.py) draws the triangles it computes from the layers of shape_manifold.domain_scene. Testable
headless."""

import numpy as np

from .picture import View

POINT_RADIUS = 9.0      # pixels within which a click grabs a path point or a keyframe
CURVE_RADIUS = 7.0      # pixels within which a click inserts a point on the curve
OVERLAY_BACKGROUND = (0.08, 0.08, 0.09, 0.72)   # RGBA behind the domain, over the viewport
OVERLAY_OPACITY = {"domain": 0.9, "control_edges": 0.8}   # layers the viewport shows through a little
STATIC_LAYERS = ("domain", "control_edges", "outline")   # drawn once per domain and view (overlay.py caches them)
HELP = ("Shape Manifold path: click: add point (on a keyframe: exactly there) | click on curve: insert | "
        "drag: move point | Ctrl+drag a keyframe: move it | right click, X: delete point | Backspace: remove "
        "last | C: open/close | Ctrl+Z, Ctrl+Shift+Z: undo, redo | Enter: finish | Esc: cancel")


def overlay_rect(region_width, region_height):
    """(x, y, width, height) of the domain overlay in a 3D Viewport's window region (pixels, y up)."""
    size = max(min(0.62 * region_height, 0.45 * region_width, 560.0), 120.0)
    return (70.0, 50.0, size, size)


class EditorState:
    """Path and keyframe points being edited over a built manifold's domain."""

    def __init__(self, spline, keyframe_points, names, outline, tessellation_points, tessellation_triangles,
                 control_triangles, rect, sequence_curve=None, labels=None):
        self.spline = spline
        # (k, 2) drawing of the path through keyframes in order that the editor opened on (None: a free path).
        # It is the path, drawn and never leaving the domain (its frames blend keys, never located), until an
        # edit makes the path a free spline through its points.
        self.sequence_curve = None if sequence_curve is None else np.asarray(sequence_curve, dtype=np.float64)
        self.names = list(names)
        self.labels = self.names if labels is None else list(labels)   # drawn at the keyframe points
        self.drag = None          # ('path', index) or ('keyframe', index) while the button is down
        self.hover = None         # domain point under the cursor (inside the overlay)
        self.preview_ms = None    # time of the last live preview
        self.message = ""
        self.area_pointer = None  # the 3D Viewport area the editor draws in (others show nothing)
        self.object_name = None   # the object edited, and its (Shape Key Lock, active key) before the editor
        self.display_before = (False, None)
        self.set_domain(keyframe_points, outline, tessellation_points, tessellation_triangles, control_triangles)
        self.fit(rect)
        self.history = [self._snapshot()]   # the path after each finished edit; the last is the current one
        self.future = []                    # edits undone, for redo

    # -- geometry ---------------------------------------------------------------------------------
    static_version = 0   # changes whenever the domain or the view does (the overlay caches its batches)

    def set_domain(self, keyframe_points, outline, tessellation_points, tessellation_triangles, control_triangles):
        self.static_version += 1
        self.keyframe_points = np.array(keyframe_points, dtype=np.float64).reshape(-1, 2)
        self.outline = np.asarray(outline, dtype=np.float64).reshape(-1, 2)
        self.tessellation_points = np.asarray(tessellation_points, dtype=np.float64).reshape(-1, 2)
        self.tessellation_triangles = np.asarray(tessellation_triangles, dtype=np.int64).reshape(-1, 3)
        self.control_triangles = np.asarray(control_triangles, dtype=np.int64).reshape(-1, 3)

    def fit(self, rect):
        self.static_version += 1
        self.rect = tuple(float(v) for v in rect)
        self.view = View.fitting([self.outline, self.keyframe_points, self.path_points()], self.rect, margin=0.08)

    def path_points(self):
        return np.asarray(self.spline.points, dtype=np.float64).reshape(-1, 2)

    def inside(self, pixel):
        return self.view.contains_pixel(pixel)

    # -- hit testing ------------------------------------------------------------------------------
    def hit(self, pixel, prefer_keyframe=False):
        """('path', i), ('keyframe', i), ('curve', s), ('domain', point) or None outside the overlay.
        Path points win over keyframes under them, unless prefer_keyframe."""
        pixel = np.asarray(pixel, dtype=np.float64)
        if not self.inside(pixel):
            return None
        path = self.path_points()
        if len(path) and not (prefer_keyframe and self._near_keyframe(pixel)):
            distance = np.linalg.norm(self.view.to_pixels(path) - pixel, axis=1)
            nearest = int(np.argmin(distance))
            if distance[nearest] <= POINT_RADIUS:
                return ('path', nearest)
        if len(self.keyframe_points):
            distance = np.linalg.norm(self.view.to_pixels(self.keyframe_points) - pixel, axis=1)
            nearest = int(np.argmin(distance))
            if distance[nearest] <= POINT_RADIUS:
                return ('keyframe', nearest)
        point = self.view.to_domain(pixel)
        if self.spline.segment_count > 0:
            s = float(self.spline.nearest_parameter(point))
            on_curve = self.view.to_pixels(np.asarray(self.spline.evaluate(s)).reshape(1, 2))[0]
            if np.linalg.norm(on_curve - pixel) <= CURVE_RADIUS:
                return ('curve', s)
        return ('domain', point)

    def _near_keyframe(self, pixel):
        if not len(self.keyframe_points):
            return False
        return float(np.linalg.norm(self.view.to_pixels(self.keyframe_points) - pixel, axis=1).min()) <= POINT_RADIUS

    # -- events -----------------------------------------------------------------------------------
    def press(self, pixel, move_keyframe=False):
        """Left button down. Returns what happened: 'add', 'add_keyframe' (a point exactly on the keyframe
        clicked), 'insert', 'grab_path', 'grab_keyframe' (move_keyframe: Ctrl held) or None."""
        hit = self.hit(pixel, prefer_keyframe=move_keyframe)
        if hit is None:
            return None
        kind, value = hit
        if kind == 'path':
            self.drag = ('path', value)
            return 'grab_path'
        if kind == 'keyframe' and move_keyframe:
            self.drag = ('keyframe', value)
            return 'grab_keyframe'
        if kind == 'keyframe':
            self.spline.append(self.keyframe_points[value].copy())
            self.hover = self.keyframe_points[value].copy()
            self._record()
            return 'add_keyframe'
        if kind == 'curve':
            index = int(self.spline.insert_on_curve(value))
            self.drag = ('path', index)
            return 'insert'
        self.spline.append(np.asarray(value, dtype=np.float64))
        self.drag = ('path', self.spline.point_count - 1)
        return 'add'

    def move(self, pixel):
        """Cursor moved. Returns 'drag_path', 'drag_keyframe', 'hover' (a new hover point) or None."""
        pixel = np.asarray(pixel, dtype=np.float64)
        point = self.view.to_domain(pixel)
        if self.drag is not None:
            kind, index = self.drag
            if kind == 'path':
                self.spline.move_point(index, point)
                self.hover = point
                return 'drag_path'
            self.keyframe_points[index] = point
            return 'drag_keyframe'
        if self.inside(pixel):
            self.hover = point
            return 'hover'
        self.hover = None
        return None

    def release(self, pixel):
        """Left button up. Returns ('keyframe_moved', index, point) after a keyframe drag, else None."""
        drag, self.drag = self.drag, None
        if drag is not None and drag[0] == 'keyframe':
            index = drag[1]
            return ('keyframe_moved', index, self.keyframe_points[index].copy())
        if drag is not None:
            self._record()
        return None

    def remove_last(self):
        if self.spline.point_count > 0:
            self.spline.remove_last()
            self.drag = None
            self._record()
            return True
        return False

    def delete_at(self, pixel):
        """Deletes the path point under the pixel; returns whether there was one."""
        hit = self.hit(pixel)
        if hit is None or hit[0] != 'path':
            return False
        self._restore((np.delete(self.path_points(), hit[1], axis=0), self.spline.closed))
        self._record()
        return True

    def toggle_closed(self):
        closed = not self.spline.closed
        self._restore((self.path_points(), closed))
        self._record()
        return closed

    # -- undo and redo of path edits, inside the editor only ------------------------------------------
    def undo(self):
        """Goes back one path edit; returns whether there was one."""
        if len(self.history) < 2 or self.drag is not None:
            return False
        self.future.append(self.history.pop())
        self._restore(self.history[-1])
        return True

    def redo(self):
        """Makes the last undone path edit again; returns whether there was one."""
        if not self.future or self.drag is not None:
            return False
        self.history.append(self.future.pop())
        self._restore(self.history[-1])
        return True

    def _snapshot(self):
        return self.path_points().copy(), bool(self.spline.closed)

    def _record(self):
        snapshot = self._snapshot()
        last = self.history[-1]
        if not (np.array_equal(snapshot[0], last[0]) and snapshot[1] == last[1]):
            self.history.append(snapshot)
            self.future.clear()

    def _restore(self, snapshot):
        points, closed = snapshot
        self.spline = type(self.spline)(np.asarray(points, dtype=np.float64).reshape(-1, 2), closed=closed)

    def through_keyframes(self):
        """Whether the path is still the one through keyframes in order that the editor opened on."""
        return self.sequence_curve is not None and len(self.history) == 1

    def curve(self):
        """(k, 2) drawing of the path, or None before it has a segment."""
        if self.through_keyframes():
            return self.sequence_curve
        if self.spline.segment_count == 0:
            return None
        return np.asarray(self.spline.sample(max(64, 24 * self.spline.segment_count)))

    def leaves_domain(self):
        """Whether the drawn path leaves the domain's outline (its frames there show the outline's shapes)."""
        curve = self.curve()
        if self.through_keyframes() or curve is None or len(self.outline) < 3:
            return False
        return not bool(np.all(inside_polygon(curve, self.outline)))

    def header_text(self):
        state = f"{self.spline.point_count} points, {'closed' if self.spline.closed else 'open'}"
        if self.leaves_domain():
            state += ", LEAVES THE DOMAIN (frames there show its edge)"
        timing = f" | preview {self.preview_ms:.0f} ms" if self.preview_ms is not None else ""
        return f"{HELP} | {state}{timing}"

    # -- what the overlay draws -------------------------------------------------------------------
    def draw_lists(self):
        """[(rgba, (k, 2) triangle vertices in region pixels)] in drawing order, and [(x, y, text)] labels."""
        static, labels = self.static_lists()
        return static + self.dynamic_lists(), labels

    def static_lists(self):
        """What changes only with the domain or the view (see static_version): background, domain fill,
        control edges, outline; and the keyframe labels."""
        x, y, width, height = self.rect
        tris = [(OVERLAY_BACKGROUND, rectangle(x, y, width, height))]
        labels = []
        for layer in self._layers():
            if layer.name in STATIC_LAYERS:
                tris += self._triangles(layer)
            elif layer.kind == "labels":
                pixels = self.view.to_pixels(np.array([point for _, point in layer.geometry]))
                labels = [(float(p[0] + 8), float(p[1] + 4), text) for (text, _), p in zip(layer.geometry, pixels)]
        return tris, labels

    def dynamic_lists(self):
        """The path, its points, the keyframe points (they can be dragged) and the hover marker."""
        tris = []
        for layer in self._layers(self.curve(), self.path_points(), self.hover):
            if layer.name not in STATIC_LAYERS and layer.kind != "labels":
                tris += self._triangles(layer)
        return tris

    def _layers(self, curve=None, path_points=None, marker=None):
        from . import native
        return native.module().domain_scene.domain_layers(
            self.outline, self.keyframe_points, self.labels, self.control_triangles,
            tessellation=(self.tessellation_points, self.tessellation_triangles), curve=curve,
            closed=self.spline.closed, path_points=path_points, marker=marker)

    def _triangles(self, layer):
        """[(rgba, (k, 2) triangle vertices in region pixels)] of one layer of the domain scene."""
        to_pixels, size, geometry = self.view.to_pixels, layer.style.size, layer.geometry
        if layer.kind == "fill":
            triangles = to_pixels(geometry[1])[geometry[2]].reshape(-1, 2) if len(geometry[2]) else np.zeros((0, 2))
        elif layer.kind == "lines":
            triangles = np.vstack([line_triangles(to_pixels(points), size, closed) for points, closed in geometry])
        elif layer.kind == "squares":
            triangles = np.vstack([rectangle(p[0] - size, p[1] - size, 2 * size, 2 * size) for p in to_pixels(geometry)])
        elif layer.kind == "discs":
            triangles = np.vstack([disc_triangles(p, size) for p in to_pixels(geometry)])
        else:
            triangles = np.vstack([ring_triangles(p, size, 2.0) for p in to_pixels(geometry)])
        return [(tuple(layer.style.color) + (OVERLAY_OPACITY.get(layer.name, 1.0),), triangles)]


def inside_polygon(points, polygon):
    """(k,) whether each of (k, 2) points lies inside the closed (m, 2) polygon (even-odd rule)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    a, b = np.asarray(polygon, dtype=np.float64), np.roll(np.asarray(polygon, dtype=np.float64), -1, axis=0)
    x, y = points[:, :1], points[:, 1:]
    crosses = (a[:, 1] > y) != (b[:, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        at = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return (np.count_nonzero(crosses & (x < at), axis=1) % 2) == 1


def rectangle(x, y, width, height):
    a, b, c, d = (x, y), (x + width, y), (x + width, y + height), (x, y + height)
    return np.array([a, b, c, a, c, d], dtype=np.float64)


def line_triangles(points, width, closed=False):
    """Triangles of a polyline of the given pixel width (each segment a quad, joints covered by overlap)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if closed and len(points) > 2:
        points = np.vstack([points, points[:1]])
    if len(points) < 2:
        return np.zeros((0, 2))
    a, b = points[:-1], points[1:]
    d = b - a
    length = np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-9)
    along = d / length * (0.5 * width)
    normal = np.column_stack([-along[:, 1], along[:, 0]])
    a, b = a - along, b + along   # overlap at joints
    quad = np.stack([a - normal, b - normal, b + normal, a - normal, b + normal, a + normal], axis=1)
    return quad.reshape(-1, 2)


def disc_triangles(centre, radius, segments=16):
    angles = np.linspace(0.0, 2.0 * np.pi, segments + 1)
    rim = np.column_stack([np.cos(angles), np.sin(angles)]) * radius + centre
    centre = np.broadcast_to(np.asarray(centre, dtype=np.float64), (segments, 2))
    return np.stack([centre, rim[:-1], rim[1:]], axis=1).reshape(-1, 2)


def ring_triangles(centre, radius, width, segments=24):
    angles = np.linspace(0.0, 2.0 * np.pi, segments + 1)
    direction = np.column_stack([np.cos(angles), np.sin(angles)])
    outer, inner = direction * radius + centre, direction * (radius - width) + centre
    return np.stack([inner[:-1], outer[:-1], outer[1:], inner[:-1], outer[1:], inner[1:]], axis=1).reshape(-1, 2)

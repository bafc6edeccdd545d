"""The domain picture, rasterised with numpy (no GPU, so it works headless and in every Blender): the
layers that shape_manifold.domain_scene describes (the domain, its control triangles, the keyframes
labelled with their shape-key names, the path with its points and frames, the current path position).

Pixels are RGBA float32 in Blender's order: row 0 at the bottom (y up), ready for
Image.pixels.foreach_set or ImagePreview.image_pixels_float.
"""

import base64
import functools
import zlib

import numpy as np

from . import font_data


@functools.lru_cache(maxsize=1)
def glyphs():
    """(95, HEIGHT, WIDTH) float32 alpha masks of printable ASCII, top row first (decoded once)."""
    raw = zlib.decompress(base64.b64decode("".join(font_data.GLYPHS_ZLIB_BASE64)))
    return np.frombuffer(raw, dtype=np.uint8).reshape(
        font_data.CHAR_COUNT, font_data.HEIGHT, font_data.WIDTH).astype(np.float32) / 255.0


class View:
    """Uniform fit of a domain bounding box into a pixel rectangle (x, y, width, height), y up."""

    def __init__(self, lower, upper, rect, margin=0.1):
        lower, upper = np.asarray(lower, dtype=np.float64), np.asarray(upper, dtype=np.float64)
        x, y, width, height = (float(v) for v in rect)
        extent = np.maximum(upper - lower, 1e-9)
        self.scale = min(width * (1.0 - 2.0 * margin) / extent[0], height * (1.0 - 2.0 * margin) / extent[1])
        self.centre = 0.5 * (lower + upper)
        self.pixel_centre = np.array([x + 0.5 * width, y + 0.5 * height])
        self.rect = (x, y, width, height)

    @classmethod
    def fitting(cls, point_sets, rect, margin=0.1):
        """The view showing every (k, 2) array of `point_sets` (empty ones ignored)."""
        points = np.vstack([np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in point_sets])
        if len(points) == 0:
            points = np.array([[-1.0, -1.0], [1.0, 1.0]])
        return cls(points.min(axis=0), points.max(axis=0), rect, margin)

    def to_pixels(self, points):
        return (np.asarray(points, dtype=np.float64) - self.centre) * self.scale + self.pixel_centre

    def to_domain(self, pixels):
        return (np.asarray(pixels, dtype=np.float64) - self.pixel_centre) / self.scale + self.centre

    def contains_pixel(self, pixel):
        x, y, width, height = self.rect
        return x <= pixel[0] <= x + width and y <= pixel[1] <= y + height


class Canvas:
    """An RGB float image, y up, with anti-aliased primitives composited over it."""

    def __init__(self, width, height, background):
        self.width, self.height = int(width), int(height)
        self.background = background
        self.rgb = np.empty((self.height, self.width, 3), dtype=np.float32)
        self.rgb[:] = background
        self.xs = np.arange(self.width, dtype=np.float64) + 0.5
        self.ys = np.arange(self.height, dtype=np.float64) + 0.5

    def composite(self, alpha, color, box=None):
        """Blends `color` with coverage `alpha` (over the whole image, or the window box = (x0, x1, y0, y1))."""
        color = np.asarray(color, dtype=np.float32)
        target = self.rgb if box is None else self.rgb[box[2]:box[3], box[0]:box[1]]
        a = np.asarray(alpha, dtype=np.float32)[..., None]
        target *= 1.0 - a
        target += a * color

    def _box(self, lower, upper):
        x0, y0 = np.floor(lower).astype(int)
        x1, y1 = np.ceil(upper).astype(int) + 1
        x0, y0 = max(x0, 0), max(y0, 0)
        x1, y1 = min(x1, self.width), min(y1, self.height)
        return (x0, x1, y0, y1) if x0 < x1 and y0 < y1 else None

    def fill_polygon(self, polygon, color, opacity=1.0, samples=4):
        """Even-odd fill of a closed (k, 2) pixel polygon, `samples` x `samples` supersampled."""
        polygon = np.asarray(polygon, dtype=np.float64)
        if len(polygon) < 3:
            return
        box = self._box(polygon.min(axis=0), polygon.max(axis=0))
        if box is None:
            return
        x0, x1, y0, y1 = box
        offsets = (np.arange(samples) + 0.5) / samples
        sub_y = (np.arange(y0, y1)[:, None] + offsets[None, :]).ravel()          # rows of sub-samples
        sub_x = (np.arange(x0, x1)[:, None] + offsets[None, :]).ravel()
        a, b = polygon, np.roll(polygon, -1, axis=0)
        crosses = (a[None, :, 1] <= sub_y[:, None]) != (b[None, :, 1] <= sub_y[:, None])   # (rows, edges)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (sub_y[:, None] - a[None, :, 1]) / (b[None, :, 1] - a[None, :, 1])
        x_cross = a[None, :, 0] + t * (b[None, :, 0] - a[None, :, 0])
        # Count crossings left of each sub-sample column: histogram of crossing columns, then cumsum.
        column = np.clip(np.ceil((x_cross - x0) * samples - 0.5), 0, len(sub_x)).astype(np.int64)
        counts = np.zeros((len(sub_y), len(sub_x) + 1), dtype=np.int32)
        rows, edges = np.nonzero(crosses)
        np.add.at(counts, (rows, column[rows, edges]), 1)
        inside = (np.cumsum(counts, axis=1)[:, :-1] % 2).astype(np.float32)
        coverage = inside.reshape(y1 - y0, samples, x1 - x0, samples).mean(axis=(1, 3))
        self.composite(coverage * opacity, color, box)

    def polyline(self, points, color, width=1.5, closed=False, opacity=1.0, dash=None):
        """Anti-aliased line through (k, 2) pixel points; dash = (on, off) lengths in pixels."""
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if closed and len(points) > 2:
            points = np.vstack([points, points[:1]])
        if len(points) < 2:
            return
        if dash is not None:
            self._dashed(points, color, width, opacity, dash)
            return
        half = 0.5 * width
        box = self._box(points.min(axis=0) - half - 1, points.max(axis=0) + half + 1)
        if box is None:
            return
        x0, x1, y0, y1 = box
        layer = np.zeros((y1 - y0, x1 - x0), dtype=np.float32)
        for a, b in zip(points[:-1], points[1:]):
            lower, upper = np.minimum(a, b) - half - 1, np.maximum(a, b) + half + 1
            sub = self._box(lower, upper)
            if sub is None:
                continue
            sx0, sx1, sy0, sy1 = sub
            px, py = np.meshgrid(self.xs[sx0:sx1], self.ys[sy0:sy1])
            d = b - a
            length2 = float(d @ d)
            t = np.zeros_like(px) if length2 == 0.0 else np.clip(((px - a[0]) * d[0] + (py - a[1]) * d[1]) / length2, 0, 1)
            distance = np.hypot(px - (a[0] + t * d[0]), py - (a[1] + t * d[1]))
            coverage = np.clip(half + 0.5 - distance, 0.0, 1.0).astype(np.float32)
            window = layer[sy0 - y0:sy1 - y0, sx0 - x0:sx1 - x0]
            np.maximum(window, coverage, out=window)
        self.composite(layer * opacity, color, box)

    def _dashed(self, points, color, width, opacity, dash):
        on, off = dash
        segments = []
        for a, b in zip(points[:-1], points[1:]):
            length = float(np.hypot(*(b - a)))
            position = 0.0
            while position < length:
                end = min(position + on, length)
                segments.append((a + (b - a) * position / max(length, 1e-12), a + (b - a) * end / max(length, 1e-12)))
                position += on + off
        for a, b in segments:
            self.polyline(np.array([a, b]), color, width, opacity=opacity)

    def _pixels_around(self, centre, reach):
        """The box of pixels within `reach` of a pixel centre and their coordinates (None if off the picture)."""
        box = self._box(centre - reach, centre + reach)
        if box is None:
            return None, None, None
        x0, x1, y0, y1 = box
        px, py = np.meshgrid(self.xs[x0:x1], self.ys[y0:y1])
        return box, px, py

    def disc(self, centre, radius, color, opacity=1.0, ring=None):
        """Filled disc (or a ring of width `ring`) at a pixel centre."""
        centre = np.asarray(centre, dtype=np.float64)
        box, px, py = self._pixels_around(centre, radius + 1)
        if box is None:
            return
        distance = np.hypot(px - centre[0], py - centre[1])
        coverage = np.clip(radius + 0.5 - distance, 0.0, 1.0)
        if ring is not None:
            coverage = np.minimum(coverage, np.clip(distance - (radius - ring) + 0.5, 0.0, 1.0))
        self.composite(coverage.astype(np.float32) * opacity, color, box)

    def square(self, centre, half, color, opacity=1.0):
        centre = np.asarray(centre, dtype=np.float64)
        box, px, py = self._pixels_around(centre, half + 1)
        if box is None:
            return
        coverage = np.clip(half + 0.5 - np.maximum(abs(px - centre[0]), abs(py - centre[1])), 0.0, 1.0)
        self.composite(coverage.astype(np.float32) * opacity, color, box)

    def text_size(self, text):
        return len(text) * font_data.WIDTH, font_data.HEIGHT

    def text(self, x, y, text, color):
        """Draws `text` with its lower-left corner at pixel (x, y), over a soft halo for contrast."""
        table = glyphs()
        codes = [min(max(ord(c), 32), 126) - font_data.FIRST_CHAR for c in text]
        if not codes:
            return
        mask = np.hstack([table[c] for c in codes])[::-1]     # y up
        height, width = mask.shape
        x, y = int(round(x)), int(round(y))
        x0, y0 = max(x, 0), max(y, 0)
        x1, y1 = min(x + width, self.width), min(y + height, self.height)
        if x0 >= x1 or y0 >= y1:
            return
        mask = mask[y0 - y:y1 - y, x0 - x:x1 - x]
        padded = np.pad(mask, 1)
        grown = np.maximum.reduce([padded[1 + dy:1 + dy + mask.shape[0], 1 + dx:1 + dx + mask.shape[1]]
                                   for dy in (-1, 0, 1) for dx in (-1, 0, 1)])
        self.composite(grown * 0.8, self.background, (x0, x1, y0, y1))
        self.composite(mask, color, (x0, x1, y0, y1))

    def rgba(self):
        """(height, width, 4) float32, alpha 1."""
        return np.concatenate([self.rgb, np.ones((self.height, self.width, 1), dtype=np.float32)], axis=2)


def _label_place(point, text_width, text_height, width, height, placed, markers):
    """Lower-left corner for a label next to `point`: the first of eight places around it that stays in
    the image and clear of the labels already placed and of the other markers (else the least bad)."""
    gap = 7.0
    candidates = [(point[0] + gap, point[1] + 2), (point[0] + gap, point[1] - 2 - text_height),
                  (point[0] - gap - text_width, point[1] + 2), (point[0] - gap - text_width, point[1] - 2 - text_height),
                  (point[0] - text_width / 2, point[1] + gap), (point[0] - text_width / 2, point[1] - gap - text_height),
                  (point[0] + gap, point[1] - text_height / 2), (point[0] - gap - text_width, point[1] - text_height / 2)]
    best, best_cost = candidates[0], None
    for x, y in candidates:
        box = (x, y, x + text_width, y + text_height)
        cost = 0.0
        outside = max(0.0, -box[0]) + max(0.0, box[2] - width) + max(0.0, -box[1]) + max(0.0, box[3] - height)
        cost += 100.0 * outside
        for other in placed:
            overlap_x = min(box[2], other[2]) - max(box[0], other[0])
            overlap_y = min(box[3], other[3]) - max(box[1], other[1])
            if overlap_x > 0 and overlap_y > 0:
                cost += overlap_x * overlap_y
        for marker in markers:
            if box[0] - 4 <= marker[0] <= box[2] + 4 and box[1] - 4 <= marker[1] <= box[3] + 4:
                cost += 50.0
        if best_cost is None or cost < best_cost:
            best, best_cost = (x, y), cost
        if cost == 0.0:
            break
    return best


def _fitted_points(layers):
    """What the view keeps in sight: the domain, the keyframes and the path's own points."""
    shown = {"domain": lambda g: g[0], "keyframes": lambda g: g, "placed_keyframes": lambda g: g,
             "path_points": lambda g: g}
    return [shown[layer.name](layer.geometry) for layer in layers if layer.name in shown]


def draw_domain(width, height, layers, background, view=None):
    """The picture of a domain's layers (shape_manifold.domain_scene.domain_layers) over `background`
    (RGB) as (height, width, 4) float32 RGBA, y up, and the View used."""
    if view is None:
        view = View.fitting(_fitted_points(layers), (0, 0, width, height), margin=0.17)
    canvas = Canvas(width, height, background)
    markers = np.vstack([np.zeros((0, 2))] + [view.to_pixels(layer.geometry) for layer in layers
                                               if layer.kind == "squares"])
    for layer in layers:
        _draw_layer(canvas, view, layer, markers)
    return canvas.rgba(), view


def _draw_layer(canvas, view, layer, markers):
    style, geometry = layer.style, layer.geometry
    if layer.kind == "fill":
        canvas.fill_polygon(view.to_pixels(geometry[0]), style.color)
    elif layer.kind == "lines":
        for points, closed in geometry:
            canvas.polyline(view.to_pixels(points), style.color, width=style.size, closed=closed, dash=style.dash)
    elif layer.kind == "squares":
        for point in view.to_pixels(geometry):
            canvas.square(point, style.size, style.color)
    elif layer.kind in ("discs", "rings"):
        for point in view.to_pixels(geometry):
            canvas.disc(point, style.size, style.color, ring=2.0 if layer.kind == "rings" else None)
    elif layer.kind == "labels":
        placed = []
        for text, point in geometry:
            pixel = view.to_pixels(np.asarray(point).reshape(1, 2))[0]
            text_width, text_height = canvas.text_size(text)
            x, y = _label_place(pixel, text_width, text_height, canvas.width, canvas.height, placed, markers)
            placed.append((x, y, x + text_width, y + text_height))
            canvas.text(x, y, text, color=style.color)

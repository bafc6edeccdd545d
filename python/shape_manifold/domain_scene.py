"""What a picture of a shape manifold's 2D domain shows, in one description that every renderer draws:
the layers in drawing order, each with its geometry in domain coordinates and its style in pixels.

The command line draws it with matplotlib (domain_picture.py), the add-on's panel with numpy and its
path editor on the GPU; each renders the layer kinds with its own primitives:
- 'fill': the domain's region, as its outline (k, 2) and the tessellation triangles over it;
- 'lines': polylines [(k, 2) points, closed];
- 'squares', 'discs', 'rings': (k, 2) centres;
- 'labels': [(text, (2,) point)] placed beside their points.
"""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Style:
    """How a layer looks: RGB colour in [0, 1], size in pixels (line width, or half side / radius of a
    marker), and for lines an optional (on, off) dash in pixels."""

    color: tuple
    size: float = 1.0
    dash: tuple = None


BACKGROUND = (0.16, 0.16, 0.17)
LABEL_LENGTH = 16   # characters of a keyframe's name shown; longer names end in '~'

STYLES = {
    "domain": Style((0.33, 0.35, 0.38)),
    "control_edges": Style((0.50, 0.53, 0.58), 1.0, (4.0, 3.0)),
    "outline": Style((0.78, 0.80, 0.84), 1.5),
    "path": Style((1.00, 0.70, 0.10), 2.5),
    "frames": Style((1.00, 0.85, 0.45), 1.6),
    "keyframes": Style((0.35, 0.62, 1.00), 4.0),
    "placed_keyframes": Style((0.55, 0.90, 1.00), 4.0),   # keyframes the artist placed by hand
    "path_points": Style((1.00, 0.45, 0.10), 5.5),
    "labels": Style((0.92, 0.94, 1.00), 14.0),
    "marker": Style((1.00, 1.00, 1.00), 6.0),               # the current path position
}


@dataclass(frozen=True)
class Layer:
    """One thing drawn: its name (a key of STYLES), kind (see the module's docstring), geometry, style."""

    name: str
    kind: str
    geometry: object
    style: Style


def label_text(name):
    return name if len(name) <= LABEL_LENGTH else name[:LABEL_LENGTH - 1] + "~"


def control_edges(control_triangles):
    """Sorted unique (a, b), a < b, edges of (t, 3) control triangles."""
    edges = set()
    for triangle in np.asarray(control_triangles, dtype=np.int64).reshape(-1, 3):
        for a, b in ((triangle[0], triangle[1]), (triangle[1], triangle[2]), (triangle[2], triangle[0])):
            edges.add((int(min(a, b)), int(max(a, b))))
    return sorted(edges)


def _points(values):
    return np.zeros((0, 2)) if values is None else np.asarray(values, dtype=np.float64).reshape(-1, 2)


def domain_layers(outline, keyframe_points, names, control_triangles=(), tessellation=None, placed=None,
                  curve=None, closed=False, path_points=None, frame_points=None, marker=None):
    """The layers of a domain picture, in drawing order; absent parts give no layer.

    outline (k, 2) closed polyline of the domain; keyframe_points (n, 2) with `names`; control_triangles
    (t, 3); tessellation (points (q, 2), triangles (r, 3)) of the domain; placed (n,) bools (keyframes
    placed by hand); curve (c, 2) the path's drawing, closed or not; path_points (p, 2) its own points;
    frame_points (f, 2) the baked frames' points; marker (2,) the current path position.
    """
    outline, keyframe_points = _points(outline), _points(keyframe_points)
    placed = np.zeros(len(keyframe_points), dtype=bool) if placed is None else np.asarray(placed, dtype=bool)
    layers = []

    def add(name, kind, geometry):
        layers.append(Layer(name, kind, geometry, STYLES[name]))

    if len(outline) >= 3:
        triangles = (np.zeros((0, 2)), np.zeros((0, 3), dtype=np.int64)) if tessellation is None else tessellation
        add("domain", "fill", (outline, np.asarray(triangles[0], dtype=np.float64), np.asarray(triangles[1])))
    edges = control_edges(control_triangles)
    if edges:
        add("control_edges", "lines", [(keyframe_points[[a, b]], False) for a, b in edges])
    if len(outline) >= 3:
        add("outline", "lines", [(outline, True)])
    if curve is not None and len(curve) >= 2:
        add("path", "lines", [(_points(curve), bool(closed))])
    if frame_points is not None and len(frame_points):
        add("frames", "discs", _points(frame_points))
    if (~placed).any():
        add("keyframes", "squares", keyframe_points[~placed])
    if placed.any():
        add("placed_keyframes", "squares", keyframe_points[placed])
    if path_points is not None and len(path_points):
        add("path_points", "rings", _points(path_points))
    if len(keyframe_points):
        add("labels", "labels", [(label_text(name), point) for name, point in zip(names, keyframe_points)])
    if marker is not None:
        add("marker", "rings", _points(marker))
    return layers

"""A picture of a shape manifold's 2D domain (the layers of domain_scene.py: the domain, its control
triangles, the keyframes labelled with their names, a path with its points and frames) as a PNG.
Uses matplotlib without a display (Agg)."""

import io

import numpy as np

from .domain_scene import BACKGROUND, domain_layers

POINTS_PER_PIXEL = 0.75   # matplotlib sizes are in points (1/72 inch); the figure is drawn at 96 dpi


def draw_domain(manifold, names, curve, closed, path_points, samples, path, size_inches=6.0):
    """Writes a PNG to `path`: domain, keyframe points with `names`, the path's (k, 2) drawing `curve`
    (closed: joined back to its start), its (p, 2) points and the (m, 2) frame `samples`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    domain = manifold.domain
    layers = domain_layers(domain.outline(), manifold.keyframe_points, names, manifold.control_triangles,
                           curve=curve, closed=closed, path_points=path_points, frame_points=samples)
    figure, axes = plt.subplots(figsize=(size_inches, size_inches), facecolor=BACKGROUND)
    axes.set_facecolor(BACKGROUND)
    for layer in layers:
        _draw_layer(axes, layer)
    axes.set_aspect("equal")
    axes.tick_params(colors="0.7")
    axes.set_title(f"shape manifold domain: {manifold.keyframe_count} keyframes", color="0.9")
    figure.tight_layout()
    png = io.BytesIO()
    figure.savefig(png, format="png", dpi=96, facecolor=BACKGROUND)
    plt.close(figure)
    try:
        with open(path, "wb") as file:   # a failed write or close (a full disk) raises
            file.write(png.getvalue())
    except OSError as error:
        raise OSError(error.errno, f"could not write the domain picture {path}: {error.strerror}") from None


def _draw_layer(axes, layer):
    style, geometry = layer.style, layer.geometry
    width = style.size * POINTS_PER_PIXEL
    if layer.kind == "fill":
        outline = geometry[0]
        axes.fill(outline[:, 0], outline[:, 1], color=style.color, linewidth=0)
    elif layer.kind == "lines":
        dashes = () if style.dash is None else tuple(d * POINTS_PER_PIXEL for d in style.dash)
        for points, closed in geometry:
            points = np.vstack([points, points[:1]]) if closed else points
            line, = axes.plot(points[:, 0], points[:, 1], color=style.color, linewidth=width)
            if dashes:
                line.set_dashes(dashes)
    elif layer.kind in ("squares", "discs", "rings"):
        marker = {"squares": "s", "discs": "o", "rings": "o"}[layer.kind]
        face = "none" if layer.kind == "rings" else style.color
        axes.plot(geometry[:, 0], geometry[:, 1], linestyle="none", marker=marker, markersize=2 * width,
                  markerfacecolor=face, markeredgecolor=style.color, markeredgewidth=2 * POINTS_PER_PIXEL)
    elif layer.kind == "labels":
        for text, (x, y) in geometry:
            axes.annotate(text, (x, y), textcoords="offset points", xytext=(6, 4), color=style.color,
                          fontsize=style.size * POINTS_PER_PIXEL)


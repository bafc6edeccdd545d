"""A picture of a shape manifold's 2D domain: its tessellation and outline, the keyframes labelled
with their names, a path and its samples. Uses matplotlib without a display (Agg)."""

import io

import numpy as np


def draw_domain(manifold, names, curve, closed, path_points, samples, path, size_inches=6.0):
    """Writes a PNG to `path`: domain, keyframe points with `names`, the path's (k, 2) drawing `curve`
    (closed: joined back to its start), its (p, 2) points and the (m, 2) frame `samples`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    domain = manifold.domain
    figure, axes = plt.subplots(figsize=(size_inches, size_inches))
    points, triangles = domain.tessellation_points, domain.tessellation_triangles
    axes.tripcolor(points[:, 0], points[:, 1], triangles, facecolors=np.full(len(triangles), 0.15), cmap="Greys",
                   vmin=0.0, vmax=1.0, edgecolors="none")
    outline = np.vstack([domain.outline(), domain.outline()[:1]])
    axes.plot(outline[:, 0], outline[:, 1], color="0.35", linewidth=1.0)
    keyframe_points = manifold.keyframe_points
    for a, b, c in manifold.control_triangles:
        corner = keyframe_points[[a, b, c, a]]
        axes.plot(corner[:, 0], corner[:, 1], color="0.75", linewidth=0.6, linestyle="--")
    if len(curve) > 0:
        if closed:
            curve = np.vstack([curve, curve[:1]])
        axes.plot(curve[:, 0], curve[:, 1], color="#e0a000", linewidth=2.0, label="path")
        axes.plot(samples[:, 0], samples[:, 1], "o", color="#e0a000", markersize=3, label="frames")
        axes.plot(path_points[:, 0], path_points[:, 1], "o", color="#d05000", markersize=7, label="path points")
    axes.plot(keyframe_points[:, 0], keyframe_points[:, 1], "s", color="#2060c0", markersize=6, label="keyframes")
    for name, (x, y) in zip(names, keyframe_points):
        axes.annotate(name, (x, y), textcoords="offset points", xytext=(5, 5), fontsize=9, color="#2060c0")
    axes.set_aspect("equal")
    axes.set_title(f"shape manifold domain: {manifold.keyframe_count} keyframes")
    axes.legend(loc="best", fontsize=8)
    figure.tight_layout()
    png = io.BytesIO()
    figure.savefig(png, format="png", dpi=120)
    plt.close(figure)
    try:
        with open(path, "wb") as file:   # a failed write or close (a full disk) raises
            file.write(png.getvalue())
    except OSError as error:
        raise OSError(error.errno, f"could not write the domain picture {path}: {error.strerror}") from None

"""Pictures of the evidence run (matplotlib, no display needed): per-frame curves of a case, a strip of
frames of every method, time against vertex count. Inputs are the report dictionaries run.py
writes to evidence.json, so the pictures show exactly the figures of the JSON."""

import matplotlib

matplotlib.use("Agg")  # files only: the run is headless

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

COLOURS = {"blender_linear": "tab:red", "blender_bezier": "tab:pink", "blender_catmull_rom": "tab:orange", "blender_bspline": "tab:brown",
           "piecewise_linear": "tab:purple", "ours_sequence": "black", "ours_exact": "tab:blue",
           "ours_progressive5": "tab:green"}
PANELS = [("length_deviation_max", "edge-length deviation, max over edges"),
          ("length_deviation_mean", "edge-length deviation, mean over edges"),
          ("smoothness_max", "second difference / diagonal, max over vertices"),
          ("smoothness_mean", "second difference / diagonal, mean over vertices"),
          ("volume_change", "|volume - linear volume| / linear volume"),
          ("truth_distance_max", "distance to the true frame / diagonal, max")]


def _measured(case_report):
    return {method: result for method, result in case_report["methods"].items() if "per_frame" in result}


def curves(name, case_report, path):
    """Per-frame curves of every measure of one case (like the paper's figures 12-14), one line per method,
    keyframes marked by grey lines, into a PNG at path."""
    methods = _measured(case_report)
    if not methods:
        return
    shown = [(key, title) for key, title in PANELS if key in next(iter(methods.values()))["per_frame"]]
    rows = (len(shown) + 1) // 2
    figure, axes = plt.subplots(rows, 2, figsize=(11, 2.8 * rows), squeeze=False, sharex=True)
    for axis, (key, title) in zip(axes.ravel(), shown):
        for method, result in methods.items():
            values = np.array([np.nan if v is None else v for v in result["per_frame"][key]])
            axis.plot(values, color=COLOURS.get(method), label=method, linewidth=1.2)
        for frame in case_report["key_frames"]:
            axis.axvline(frame, color="0.8", linewidth=0.8, zorder=0)
        axis.set_yscale("log", nonpositive="mask")
        axis.set_title(title, fontsize=9)
    for axis in axes.ravel()[len(shown):]:
        axis.set_visible(False)
    for axis in axes[-1]:
        axis.set_xlabel("frame")
    axes[0, 0].legend(fontsize=7, ncol=2)
    figure.suptitle(f"{name}: {case_report['description']} ({case_report['vertices']:,} vertices)", fontsize=10)
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)


def _strip_frames(case, most=9):
    """The key frames and the frames halfway between them (where blends are furthest from both keys),
    from at most `most` // 2 consecutive steps of the path, starting at the first."""
    m = case.frames_per_segment
    steps = min(len(case.path) - 1, most // 2)
    return np.unique(np.round(np.arange(2 * steps + 1) * m / 2).astype(int))


def _shaded_polygons(positions, polygons):
    """(polygon corner arrays, grey levels) lit by a fixed light, for Poly3DCollection."""
    light = np.array([0.4, -0.6, 0.7]) / np.linalg.norm([0.4, -0.6, 0.7])
    faces = [positions[polygon] for polygon in polygons]
    normals = np.array([np.cross(face[1] - face[0], face[-1] - face[0]) for face in faces])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    return faces, 0.35 + 0.6 * np.abs(normals @ light)


def strip(case, frames_of, case_report, path):
    """A picture strip: one row per method, the key frames and the frames halfway between them, each
    labelled with its largest edge-length deviation; into a PNG at path."""
    shown = _strip_frames(case)
    count = len(shown)
    starts = np.concatenate([[0], np.cumsum(case.polygon_sizes)[:-1]])
    polygons = [case.corner_vertices[s:s + n] for s, n in zip(starts, case.polygon_sizes)]
    points = np.concatenate([frames.reshape(-1, 3) for frames in frames_of.values()])
    lower, upper = np.percentile(points, 0.5, axis=0), np.percentile(points, 99.5, axis=0)
    centre, radius = (lower + upper) / 2, (upper - lower).max() / 2
    key_frames = set(case.key_frames.tolist())
    figure = plt.figure(figsize=(1.7 * count, 2.0 * len(frames_of)))
    for row, (method, frames) in enumerate(frames_of.items()):
        deviation = case_report["methods"][method]["per_frame"]["length_deviation_max"]
        for column, frame in enumerate(shown):
            axis = figure.add_subplot(len(frames_of), count, row * count + column + 1, projection="3d")
            faces, grey = _shaded_polygons(frames[frame], polygons)
            axis.add_collection3d(Poly3DCollection(faces, facecolors=np.outer(grey, [0.55, 0.7, 0.95]),
                                                   edgecolors=(0, 0, 0, 0.25), linewidths=0.2))
            for k in range(3):
                getattr(axis, f"set_{'xyz'[k]}lim")(centre[k] - radius, centre[k] + radius)
            axis.set_box_aspect((1, 1, 1))
            axis.view_init(elev=18, azim=-55)
            axis.set_axis_off()
            label = "key " if frame in key_frames else ""
            axis.set_title(f"{label}frame {frame}\nmax dl {100 * deviation[frame]:.2g} %", fontsize=7)
            if column == 0:
                axis.text2D(-0.1, 0.5, method, transform=axis.transAxes, rotation=90, va="center", fontsize=8)
    figure.suptitle(f"{case.name}: key frames and halfway frames; dl: largest edge-length deviation", fontsize=10)
    figure.tight_layout()
    figure.savefig(path, dpi=80)
    plt.close(figure)


def timing(rows, path):
    """Seconds of every stage against vertex count, log-log, one line per stage; into a PNG at path."""
    stages = [key for key in rows[0] if key not in ("mesh", "vertices", "keyframes")]
    vertices = [row["vertices"] for row in rows]
    order = np.argsort(vertices)
    figure, axis = plt.subplots(figsize=(7.5, 5))
    for stage in stages:
        style = "--" if stage.startswith("blender") else "-"
        axis.plot(np.array(vertices)[order], np.array([row[stage] for row in rows])[order], style, marker="o", label=stage)
    axis.set_xscale("log")
    axis.set_yscale("log")
    axis.set_xlabel("vertices")
    axis.set_ylabel("seconds")
    axis.grid(True, which="both", linewidth=0.3)
    axis.legend(fontsize=8)
    axis.set_title("time of each stage (dashed: Blender evaluating one frame of its shape keys)", fontsize=9)
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)

"""The shipped example: a bar twisted by 0 and by 270 degrees, interpolated through its features.

Writes to the folder given as the first argument (default: results/):
  twisted_bar_frame_NN.obj   the interpolated frames, keyframes included
  twisted_bar_linear_NN.obj  Blender's linear per-vertex blend of the same keyframes, for comparison
  twisted_bar.txt            per frame: max relative edge-length error and end cross-section size
Run it with /usr/bin/python3 and python/ on PYTHONPATH (scripts/run_example.sh does both).
"""

import pathlib
import sys

import numpy as np

import shape_manifold as sm

SEGMENTS, FRAMES, TWIST_DEGREES = 40, 13, 270.0


def bar(twist_degrees):
    """A square tube along z, 4 vertices per ring, twisted linearly along its length."""
    rings = []
    for k in range(SEGMENTS + 1):
        z = k / SEGMENTS
        angle = np.radians(twist_degrees) * z + np.radians(45.0) + np.arange(4) * np.pi / 2
        rings.append(np.column_stack([0.1 * np.cos(angle), 0.1 * np.sin(angle), np.full(4, z)]))
    return np.concatenate(rings)


def bar_quads():
    quads = [[4 * k + j, 4 * k + (j + 1) % 4, 4 * (k + 1) + (j + 1) % 4, 4 * (k + 1) + j]
             for k in range(SEGMENTS) for j in range(4)]
    return np.array(quads, dtype=np.int32).ravel(), np.full(len(quads), 4, dtype=np.int32)


def end_size(positions):
    """Radius of the last ring relative to the first: 1 when the cross-section keeps its size."""
    first, last = positions[:4], positions[-4:]
    return np.linalg.norm(last - last.mean(0), axis=1).mean() / np.linalg.norm(first - first.mean(0), axis=1).mean()


def main(out):
    out.mkdir(parents=True, exist_ok=True)
    corners, sizes = bar_quads()
    poses = np.stack([bar(0.0), bar(TWIST_DEGREES)])
    topology = sm.MeshTopology.from_polygons(len(poses[0]), corners, sizes)
    keyframes = sm.pose_features(topology, poses)
    weights = np.linspace(0.0, 1.0, FRAMES)
    features = np.array([(1 - w) * keyframes[0] + w * keyframes[1] for w in weights])
    linear = np.array([(1 - w) * poses[0] + w * poses[1] for w in weights])
    accurate = sm.Reconstructor(topology, sm.ReconstructionOptions(mode=sm.ReconstructionMode.Accurate))
    frames, reports = sm.reconstruct_sequence(accurate, features, linear)
    lines = ["frame  weight  max_length_error  end_size(ours)  end_size(linear blend)"]
    for f, (w, report) in enumerate(zip(weights, reports)):
        sm.write_obj(str(out / f"twisted_bar_frame_{f:02d}.obj"), frames[f], corners, sizes)
        sm.write_obj(str(out / f"twisted_bar_linear_{f:02d}.obj"), linear[f], corners, sizes)
        lines.append(f"{f:5d}  {w:6.3f}  {report.max_relative_length_error:16.5f}  {end_size(frames[f]):14.3f}"
                     f"  {end_size(linear[f]):22.3f}")
    (out / "twisted_bar.txt").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {2 * FRAMES} OBJ files and twisted_bar.txt to {out}")


if __name__ == "__main__":
    main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "results"))

"""Shape keys that move only part of a mesh, as a face rig's keys move the brows or the mouth: how far the
part that no key touches sways between the keys, with ShapeManifoldOptions.hold_still_vertices and
without, and how far the part that a segment's two keys agree on (the mouth while the brows rise) leaves
where they have it, along the keys' sequence (ShapeManifold.sample_sequence()) and with the sequence's
weights alone (sample_weights()).

    PYTHONPATH=.:python /usr/bin/python3 -m evidence.local_keys [--datasets PATH] [--brows A] [--mouth B]

From face-poses (file-name order): pose 0 is the rest; a brows key takes pose A's displacement above a
band across the face (full above 0.7 of its height, none below 0.55, smooth between), a mouth key pose
B's below another (full below 0.35, none above 0.5), and a third key both. The keys in order rest,
brows, both, mouth, 8 frames a step (fast mode). Printed per setting: the largest distance of an
untouched vertex (a vertex that no key moves, nor any of its neighbours) from its rest position, the
largest distance of any vertex from the vertex blend of the sequence's weights, both over the
bounding-box diagonal, and the time per frame; then, for the sequence and for its weights alone, the
largest distance of a vertex that a segment's two keys agree on from their position over the frames of
that segment, over the diagonal, and how many vertices leave it by more than a thousandth of it.
"""

import argparse
import pathlib
import time

import numpy as np

import shape_manifold as sm

BROWS_BAND = (0.55, 0.7)   # share of the height below which the brows key moves nothing, above which fully
MOUTH_BAND = (0.35, 0.5)   # share of the height below which the mouth key moves fully, above which nothing
FRAMES_PER_STEP = 8


def band(heights, start, end):
    """0 below start, 1 above end, smoothstep between."""
    t = np.clip((heights - start) / (end - start), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def local_keys(topology, rest, upper_pose, lower_pose, axis=1):
    """(keys (4, #V, 3): rest, upper, both, lower; untouched (#V,) flags) for keys that move the upper and
    the lower part of the rest shape (along `axis`) as the two poses do there."""
    rest = np.asarray(rest, dtype=np.float64)
    height = rest[:, axis]
    share = (height - height.min()) / np.ptp(height)
    upper_mask = band(share, *BROWS_BAND)
    lower_mask = 1.0 - band(share, *MOUTH_BAND)
    upper = rest + (np.asarray(upper_pose) - rest) * upper_mask[:, None]
    lower = rest + (np.asarray(lower_pose) - rest) * lower_mask[:, None]
    keys = np.stack([rest, upper, upper + lower - rest, lower])
    still = np.all(keys == rest, axis=(0, 2))
    edges = topology.edges
    untouched = still.copy()
    untouched[edges[~(still[edges[:, 0]] & still[edges[:, 1]])].ravel()] = False
    return keys, untouched


def keys_in_order(keys, frames_per_step=FRAMES_PER_STEP):
    """(KeyframeSequence through the keys in order, its parameters at frames_per_step frames a step)."""
    sequence = sm.KeyframeSequence(len(keys), list(range(len(keys))), False)
    return sequence, sequence.parameters_per_segment(frames_per_step)


def sway(topology, keys, untouched, hold, frames_per_step=FRAMES_PER_STEP):
    """{"untouched_sway", "from_vertex_blend", "seconds_per_frame"} of the keys in order with
    hold_still_vertices = hold."""
    options = sm.ShapeManifoldOptions(hold_still_vertices=hold)
    manifold = sm.ShapeManifold(topology, keys, options)
    sequence, parameters = keys_in_order(keys, frames_per_step)
    started = time.perf_counter()
    frames, _ = manifold.sample_sequence(sequence, parameters)
    seconds = (time.perf_counter() - started) / len(parameters)
    diagonal = sm.bounding_box_diagonal(keys[0])
    blend = np.tensordot(sequence.weights_along(parameters), keys, axes=1)
    return {"untouched_sway": float(np.linalg.norm(frames[:, untouched] - keys[0][untouched], axis=2).max() / diagonal),
            "from_vertex_blend": float(np.linalg.norm(frames - blend, axis=2).max() / diagonal),
            "seconds_per_frame": seconds}


def agreed_drift(keys, parameters, frames):
    """(largest distance over the diagonal, vertices beyond a thousandth of it) of the vertices that a
    segment's two keys agree on from their position, over the frames of keys in order."""
    diagonal = sm.bounding_box_diagonal(keys[0])
    drift = np.zeros(keys.shape[1])
    for frame, parameter in zip(frames, parameters):
        segment = min(int(parameter), len(keys) - 2)
        agreed = np.all(keys[segment] == keys[segment + 1], axis=1)
        drift[agreed] = np.maximum(drift[agreed], np.linalg.norm(frame[agreed] - keys[segment][agreed], axis=1))
    return float(drift.max() / diagonal), int((drift > 1e-3 * diagonal).sum())


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--datasets", type=pathlib.Path, default=pathlib.Path(__file__).resolve().parents[2] / "shared" / "datasets")
    parser.add_argument("--brows", type=int, default=3, help="pose whose upper part the brows key takes")
    parser.add_argument("--mouth", type=int, default=5, help="pose whose lower part the mouth key takes")
    args = parser.parse_args(argv)
    files = sm.keyframe_files([args.datasets / "face-poses"])
    topology, poses, _, _ = sm.read_keyframes(files)
    keys, untouched = local_keys(topology, poses[0], poses[args.brows], poses[args.mouth])
    reach = np.linalg.norm(keys - keys[0], axis=2).max() / sm.bounding_box_diagonal(keys[0])
    print(f"face-poses, brows from {files[args.brows].name}, mouth from {files[args.mouth].name}: "
          f"{untouched.sum()} of {len(untouched)} vertices untouched, keys move up to {reach:.4f} of the diagonal")
    for hold in (True, False):
        figures = sway(topology, keys, untouched, hold)
        print(f"hold_still_vertices={hold!s:5}  untouched sway {figures['untouched_sway']:.2e}  "
              f"largest distance from the vertex blend {figures['from_vertex_blend']:.4f}  "
              f"{1000 * figures['seconds_per_frame']:.0f} ms/frame")
    manifold = sm.ShapeManifold(topology, keys)
    sequence, parameters = keys_in_order(keys)
    for route, frames in (("sequence", manifold.sample_sequence(sequence, parameters)[0]),
                          ("weights alone", manifold.sample_weights(sequence.weights_along(parameters))[0])):
        drift, count = agreed_drift(keys, parameters, frames)
        print(f"{route:13}  what two consecutive keys agree on: moves up to {drift:.4f} of the diagonal, "
              f"{count} vertices more than 0.001")


if __name__ == "__main__":
    main()

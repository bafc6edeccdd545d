"""Keys taken from a captured motion at uneven frames, as an animator keys the poses that matter: how far
the in-betweens at every whole frame stand from the true frames when the sequence is timed by the keys'
frames, when every gap is taken as equal, and with Blender's linear keys at those frames.

    PYTHONPATH=.:python /usr/bin/python3 -m evidence.key_times [--datasets PATH] [--keys 1 3 4 8 ...]

The gallop's frames are numbered from 1 here, as its files are. For each set of key frames, open (from
the first key to the last) and closed (round the cycle back to the first), fast mode:

  ours         KeyframeSequence with key_times at the keys' frames, reconstructed at every whole frame
  equal_gaps   the same frames of the sequence without key times (each segment in equal steps)
  linear       the keys' positions blended linearly between consecutive keys at their frames (Blender's
               linear shape keys)
  vertex_c2    ours' weights applied to the keys' positions (the timed curve without the shape space)

Printed: RMS distance to the true frames over the diagonal (measures.ground_truth_distance), and ours
over linear.
"""

import argparse
import pathlib

import numpy as np

import shape_manifold as sm
from shape_manifold import sampling

from . import cases as evidence_cases
from .measures import ground_truth_distance, interpolate_between_keys
from .run import DATASETS

KEY_SETS = ((1, 3, 4, 8, 11, 12, 17, 20), (2, 5, 6, 10, 14, 15, 19, 23), (1, 4, 9, 11, 16, 21))
METHODS = ("ours", "equal_gaps", "linear", "vertex_c2")


def rms(frames, truth):
    """RMS over frames and vertices of the distance to the true frames, over their diagonal."""
    diagonal = sm.bounding_box_diagonal(truth.reshape(-1, 3))
    return float(np.sqrt(np.mean(ground_truth_distance(frames, truth, diagonal)[2] ** 2)))


def distances(topology, capture, key_frames, closed):
    """{method: RMS distance to the true frames} of keys at key_frames (indices into the (F, #V, 3) capture,
    increasing; closed: round the cycle, frame 0 after frame F - 1)."""
    start = key_frames[0]
    capture = np.roll(capture, -start, axis=0)
    frames = np.asarray(key_frames) - start
    truth = capture if closed else capture[:frames[-1] + 1]
    keys = capture[frames]
    manifold = sm.ShapeManifold(topology, keys)
    order = list(range(len(keys)))
    timed = sampling.played_sequence(manifold, sm.KeyframeSequence(len(keys), order, closed, list(frames) + (
        [len(capture)] if closed else [])))
    parameters = sampling.whole_frames(timed)
    untimed = sampling.played_sequence(manifold, sm.KeyframeSequence(len(keys), order, closed))
    linear = interpolate_between_keys(keys, frames, len(capture) if closed else None)
    return {"ours": rms(manifold.sample_sequence(timed, parameters)[0], truth),
            "equal_gaps": rms(manifold.sample_sequence(untimed, parameters)[0], truth),
            "linear": rms(linear, truth),
            "vertex_c2": rms(np.einsum("fk,kvx->fvx", timed.weights_along(parameters), keys), truth)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", type=pathlib.Path, default=DATASETS, help=f"pose sets (default {DATASETS})")
    parser.add_argument("--keys", type=int, nargs="+", action="append",
                        help="key frames of the gallop, from 1 (may repeat; default: three uneven sets)")
    args = parser.parse_args(argv)
    folder = args.datasets / evidence_cases.GALLOP_FOLDER
    if not folder.is_dir():
        raise SystemExit(f"no {evidence_cases.GALLOP_FOLDER} folder in {args.datasets}")
    topology, capture, _, _ = sm.read_keyframes(sm.keyframe_files([folder]))
    print("keys (frames from 1)               " + "  ".join(f"{m:>10s}" for m in METHODS) + "  ours/linear")
    for key_set in args.keys or KEY_SETS:
        for closed in (False, True):
            result = distances(topology, capture, [k - 1 for k in key_set], closed)
            label = f"{' '.join(map(str, key_set))} {'closed' if closed else 'open'}"
            print(f"{label:34s} " + "  ".join(f"{result[m]:10.4f}" for m in METHODS) +
                  f"  {result['ours'] / result['linear']:11.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

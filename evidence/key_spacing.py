"""Keys taken from a closed captured cycle at every spacing and phase: how far ours, Blender's linear blend
and the same weights as ours applied to the keys' positions stand from the true in-betweens.

    PYTHONPATH=.:python /usr/bin/python3 -m evidence.key_spacing [--datasets PATH] [--spacings 2 3 4 6 8]

The evidence run takes the gallop's keys every 3rd, 4th and 6th frame from frame 0 only. Here every
spacing k that divides the cycle, from every phase p (keys at frames p, p + k, ...), closed, fast mode:

  ours         the KeyframeSequence's blend of lengths and angles, reconstructed (ours_sequence)
  linear       the keys' positions blended linearly between consecutive keys (Blender's linear shape keys)
  vertex_c2    the KeyframeSequence weights applied to the keys' positions: ours without its space, which
               tells the interpolating curve's share of an error from the reconstruction's

Printed per case: RMS distance to the true frames over the diagonal (measures.ground_truth_distance) and
the ratios ours / linear and ours / vertex_c2; then per spacing the mean over phases. Last, how far the
cycle is from itself shifted by a quarter and by half of its length: a capture of two strides (the gallop's
24 frames) repeats after half of them, and keys sparser than two a stride cannot tell its motion from
motion running backwards, whatever the interpolation.
"""

import argparse
import pathlib

import numpy as np

import shape_manifold as sm
from shape_manifold import sampling

from . import cases as evidence_cases
from .interpolation_bound import truth_rms
from .measures import interpolate_between_keys
from .methods import topology_of
from .run import DATASETS

SPACINGS = (2, 3, 4, 6, 8)


def phase_case(sequence, corners, sizes, step, phase):
    """The closed captured case of a cycle (F, #V, 3) with keys every step-th frame from frame `phase`."""
    return evidence_cases.captured_case(f"every{step}_from{phase}", f"keys every {step} from frame {phase}",
                                        np.roll(sequence, -phase, axis=0), corners, sizes, step, closed=True)


def distances(case):
    """{"ours", "linear", "vertex_c2"}: RMS distance to the case's true frames over the diagonal."""
    keys = case.keyframes[case.path]
    manifold = sm.ShapeManifold(topology_of(case), keys)
    sequence = sampling.played_sequence(manifold, sm.KeyframeSequence(len(keys), list(range(len(keys))), True))
    parameters = sequence.parameters_per_segment(case.frames_per_segment)
    weights = sequence.weights_along(parameters)
    return {"ours": truth_rms(manifold.sample_sequence(sequence, parameters)[0], case),
            "linear": truth_rms(interpolate_between_keys(keys, case.key_frames, case.frame_count), case),
            "vertex_c2": truth_rms(np.einsum("fk,kvx->fvx", weights, keys), case)}


def self_distance(sequence, shift):
    """RMS over frames and vertices of the distance from each frame to the frame `shift` later round the
    cycle, over the diagonal of all frames."""
    diagonal = sm.bounding_box_diagonal(sequence.reshape(-1, 3))
    shifted = np.roll(sequence, -shift, axis=0)
    return float(np.sqrt(np.mean(np.sum((sequence - shifted) ** 2, axis=2)))) / diagonal


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", type=pathlib.Path, default=DATASETS, help=f"pose sets (default {DATASETS})")
    parser.add_argument("--spacings", type=int, nargs="+", default=list(SPACINGS), help="key spacings (frames)")
    args = parser.parse_args(argv)
    folder = args.datasets / evidence_cases.GALLOP_FOLDER
    if not folder.is_dir():
        raise SystemExit(f"no {evidence_cases.GALLOP_FOLDER} folder in {args.datasets}")
    _, sequence, corners, sizes = sm.read_keyframes(sm.keyframe_files([folder]))
    print("case              ours     linear   vertex_c2   ours/linear  ours/vertex_c2")
    for step in args.spacings:
        if len(sequence) % step or len(sequence) // step < 3:
            print(f"every {step}: does not divide the {len(sequence)} frames into 3 keys or more")
            continue
        ratios = []
        for phase in range(step):
            result = distances(phase_case(sequence, corners, sizes, step, phase))
            ratios.append((result["ours"] / result["linear"], result["ours"] / result["vertex_c2"]))
            print(f"every{step}_from{phase:<6d} {result['ours']:.4f}   {result['linear']:.4f}   {result['vertex_c2']:.4f}"
                  f"      {ratios[-1][0]:.3f}        {ratios[-1][1]:.3f}")
        mean = np.mean(ratios, axis=0)
        print(f"every {step}, mean over {step} phases: ours/linear {mean[0]:.3f}, ours/vertex_c2 {mean[1]:.3f}, "
              f"ours closer than linear at {sum(r[0] < 1.0 for r in ratios)} of {step}")
    frames = len(sequence)
    print(f"the cycle against itself shifted by {frames // 4} frames: {self_distance(sequence, frames // 4):.4f}, "
          f"by {frames // 2}: {self_distance(sequence, frames // 2):.4f} of the diagonal")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
